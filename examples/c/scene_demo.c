/* Plans round a wall of four robots (circles) and a box (a convex polygon) with the
 * anytime planner of the default planner (embedded model + three-obstacle assistant),
 * through the C API: builds the scene piece by piece, plans with a rounds budget (the
 * same footsteps on every machine), re-plans the scene read back from its JSON text,
 * walks the plan step by step re-planning from the plan being walked, forecasts the
 * scene's steps, and shows what bad input returns.
 *
 * Build (after `cargo build -p footstepnet-c`):
 *   cc examples/c/scene_demo.c -Ibindings/c -Ltarget/debug -lfootstepnet_c \
 *      -Wl,-rpath,$PWD/target/debug -lm -o scene_demo && ./scene_demo
 *
 * Prints one line per footstep, "anytime foot x y theta" (17 significant digits), then
 * the plan's summary, the forecasts and the errors. Exits 0 on success. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "footstepnet.h"

#define CHECK(call)                                                              \
  do {                                                                           \
    FsnStatus s_ = (call);                                                       \
    if (s_ != FSN_STATUS_OK) {                                                   \
      fprintf(stderr, "%s failed (%d): %s\n", #call, (int)s_, fsn_last_error()); \
      return 1;                                                                  \
    }                                                                            \
  } while (0)

/* Plans `scene` into a buffer sized by a first call (a caller with a fixed buffer, e.g.
 * 256 footsteps, plans once). With a rounds budget both calls give the same plan. */
static FsnFootstep *plan(FsnPlanner *planner, const FsnScene *scene, const FsnAnytimeOptions *o,
                         FsnAnytimeResult *r) {
  FsnStatus s = fsn_plan_anytime(planner, scene, o, NULL, 0, r);
  if (s != FSN_STATUS_BUFFER_TOO_SMALL) {
    fprintf(stderr, "expected BUFFER_TOO_SMALL, got %d: %s\n", (int)s, fsn_last_error());
    return NULL;
  }
  FsnFootstep *steps = malloc(r->n_footsteps * sizeof *steps);
  s = fsn_plan_anytime(planner, scene, o, steps, r->n_footsteps, r);
  if (s != FSN_STATUS_OK) {
    fprintf(stderr, "fsn_plan_anytime failed (%d): %s\n", (int)s, fsn_last_error());
    free(steps);
    return NULL;
  }
  return steps;
}

int main(void) {
  FsnPlanner *planner = NULL;
  CHECK(fsn_planner_new_default(&planner));

  /* The support foot, the target, a wall of four robots across the way and a box. */
  FsnFootstep start = {-1.2, 0.1, 0.0, FSN_FOOT_LEFT};
  FsnFootstep target = {0.4, 0.0, 0.0, FSN_FOOT_RIGHT};
  FsnScene *scene = NULL;
  CHECK(fsn_scene_new(start, target, &scene));
  FsnCircle robots[4];
  for (int k = 0; k < 4; k++) robots[k] = (FsnCircle){-0.4, -0.36 + 0.24 * k, 0.15};
  CHECK(fsn_scene_add_circles(scene, robots, 4));
  FsnPoint box[4] = {{-0.5, 0.45}, {-0.3, 0.45}, {-0.3, 0.6}, {-0.5, 0.6}};
  CHECK(fsn_scene_add_polygon(scene, box, 4));

  FsnAnytimeOptions options = fsn_anytime_options_default();
  options.budget_kind = FSN_BUDGET_ROUNDS; /* deterministic; a robot uses FSN_BUDGET_TIME */
  options.budget_rounds = 4;
  FsnAnytimeResult r;
  FsnFootstep *steps = plan(planner, scene, &options, &r);
  if (!steps) return 1;
  for (size_t i = 0; i < r.n_footsteps; i++)
    printf("anytime %s %.17g %.17g %.17g\n", steps[i].foot == FSN_FOOT_LEFT ? "left" : "right",
           steps[i].x, steps[i].y, steps[i].theta);
  printf("summary steps %zu reached %d valid %d problems %zu source %s rounds %u exhausted %d "
         "first_valid %d\n",
         r.steps, r.reached, r.valid, r.n_problems, r.source, r.rounds, r.exhausted,
         r.first_valid_ms >= 0.0);

  /* The scene's JSON text (for a log or `footstepnet plan --scene`), read back: the same
   * plan. */
  size_t len = 0;
  if (fsn_scene_to_json(scene, NULL, 0, &len) != FSN_STATUS_BUFFER_TOO_SMALL) return 1;
  char *json = malloc(len + 1);
  CHECK(fsn_scene_to_json(scene, json, len + 1, &len));
  FsnScene *again = NULL;
  CHECK(fsn_scene_from_json(json, &again));
  free(json);
  FsnAnytimeResult r2;
  FsnFootstep *steps2 = plan(planner, again, &options, &r2);
  if (!steps2) return 1;
  int same = r2.n_footsteps == r.n_footsteps;
  for (size_t i = 0; same && i < r.n_footsteps; i++)
    same = steps[i].x == steps2[i].x && steps[i].y == steps2[i].y &&
           steps[i].theta == steps2[i].theta && steps[i].foot == steps2[i].foot;
  printf("json_same %d\n", same);
  free(steps2);
  fsn_scene_free(again);

  /* A robot's loop: take the plan's first step, then re-plan from where the foot landed
   * with the plan being walked (options.previous), until the target foot is on the
   * target. Given the plan, the planner keeps to its way round the wall (planned afresh
   * every step it may change sides from one step to the next). A robot passes its
   * measured footstep and FSN_BUDGET_TIME; a fixed buffer of 256 footsteps. */
  static FsnFootstep walked[256], next[256]; /* max_steps (200) + 1 footsteps fit */
  if (!r.valid || r.n_footsteps > 256) {
    fprintf(stderr, "no valid plan to walk\n");
    return 1;
  }
  size_t n_walked = r.n_footsteps;
  memcpy(walked, steps, n_walked * sizeof *steps);
  free(steps);
  FsnAnytimeOptions walk = options;
  size_t taken = 0;
  int arrived = n_walked == 1;
  while (!arrived && taken < 400) {
    CHECK(fsn_scene_set_start(scene, walked[1])); /* the foot landed as planned */
    taken++;
    if (n_walked == 2) {
      arrived = 1;
      break;
    }
    walk.previous = walked;
    walk.n_previous = n_walked;
    FsnAnytimeResult rw;
    CHECK(fsn_plan_anytime(planner, scene, &walk, next, 256, &rw));
    if (!rw.valid) break;
    memcpy(walked, next, rw.n_footsteps * sizeof *next);
    n_walked = rw.n_footsteps;
    arrived = n_walked == 1;
  }
  printf("walk steps %zu arrived %d\n", taken, arrived);
  CHECK(fsn_scene_set_start(scene, start));

  /* Forecasts: the planner where the critic cannot see (walls, polygons), the critic in a
   * scene with one circle. */
  FsnSceneForecast f;
  CHECK(fsn_forecast_scene(planner, scene, &f));
  printf("forecast_scene %.17g method %d in_range %d\n", f.steps, (int)f.method,
         f.in_training_range);
  FsnScene *one = NULL;
  CHECK(fsn_scene_new(start, target, &one));
  CHECK(fsn_scene_add_circle(one, (FsnCircle){-0.4, 0.6, 0.1}));
  CHECK(fsn_forecast_scene(planner, one, &f));
  printf("forecast_critic %.17g method %d in_range %d\n", f.steps, (int)f.method,
         f.in_training_range);
  fsn_scene_free(one);

  /* Bad input: an error status and the library's message, the scene unchanged. */
  FsnPoint bow_tie[4] = {{0.0, 0.0}, {1.0, 1.0}, {1.0, 0.0}, {0.0, 1.0}};
  FsnStatus s = fsn_scene_add_polygon(scene, bow_tie, 4);
  printf("error bad_polygon %d %s\n", (int)s, fsn_last_error());
  FsnPoint line[3] = {{0.0, 0.0}, {0.5, 0.0}, {1.0, 0.0}};
  s = fsn_scene_add_polygon(scene, line, 3);
  printf("error degenerate_polygon %d %s\n", (int)s, fsn_last_error());
  s = fsn_scene_add_circle(scene, (FsnCircle){NAN, 0.0, 0.1});
  printf("error nan_circle %d %s\n", (int)s, fsn_last_error());
  options.budget_kind = FSN_BUDGET_TIME;
  options.budget_ms = NAN;
  s = fsn_plan_anytime(planner, scene, &options, NULL, 0, &r);
  printf("error nan_budget %d %s\n", (int)s, fsn_last_error());
  s = fsn_plan_anytime(planner, NULL, NULL, NULL, 0, &r);
  printf("error null_scene %d %s\n", (int)s, fsn_last_error());
  size_t n_circles = 0, n_polygons = 0;
  CHECK(fsn_scene_obstacle_counts(scene, &n_circles, &n_polygons));
  printf("obstacles %zu %zu\n", n_circles, n_polygons);

  fsn_scene_free(scene);
  fsn_planner_free(planner);
  return 0;
}
