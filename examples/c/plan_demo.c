/* Plans the README's demo scene (`footstepnet plan` with no arguments) with the roll-out
 * planner and the options of `footstepnet plan --rollouts 16`, through the C API,
 * forecasts a few candidate targets, and shows an error message.
 *
 * Build (after `cargo build -p footstepnet-c`):
 *   cc examples/c/plan_demo.c -Ibindings/c -Ltarget/debug -lfootstepnet_c \
 *      -Wl,-rpath,$PWD/target/debug -lm -o plan_demo && ./plan_demo
 *
 * Prints one line per footstep, "foot x y theta" (17 significant digits), then the
 * forecasts. Exits 0 on success. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include "footstepnet.h"

#define CHECK(call)                                                              \
  do {                                                                           \
    FsnStatus s_ = (call);                                                       \
    if (s_ != FSN_STATUS_OK) {                                                   \
      fprintf(stderr, "%s failed (%d): %s\n", #call, (int)s_, fsn_last_error()); \
      return 1;                                                                  \
    }                                                                            \
  } while (0)

int main(void) {
  FsnModel *model = NULL;
  FsnPlanner *planner = NULL;
  CHECK(fsn_model_new_default(&model));
  CHECK(fsn_planner_new(model, &planner));
  fsn_model_free(model); /* the planner keeps what it needs */

  const double deg = M_PI / 180.0;
  FsnFootstep start = {-1.2, 0.6, -30.0 * deg, FSN_FOOT_LEFT};
  FsnFootstep target = {0.0, 0.0, 0.0, FSN_FOOT_RIGHT};
  FsnCircle obstacles[1] = {{-0.55, 0.25, 0.15}};
  FsnPlanOptions options = fsn_plan_options_default(); /* the CLI's defaults */

  /* Ask for the size first, then plan into a buffer of that size. */
  FsnPlanResult result;
  FsnStatus s = fsn_plan(planner, start, target, obstacles, 1, &options, NULL, 0, &result);
  if (s != FSN_STATUS_BUFFER_TOO_SMALL) {
    fprintf(stderr, "expected BUFFER_TOO_SMALL, got %d: %s\n", (int)s, fsn_last_error());
    return 1;
  }
  FsnFootstep *steps = malloc(result.n_footsteps * sizeof *steps);
  CHECK(fsn_plan(planner, start, target, obstacles, 1, &options, steps, result.n_footsteps, &result));
  for (size_t i = 0; i < result.n_footsteps; i++)
    printf("%s %.17g %.17g %.17g\n", steps[i].foot == FSN_FOOT_LEFT ? "left" : "right", steps[i].x,
           steps[i].y, steps[i].theta);
  printf("steps %zu reached %d valid %d problems %zu\n", result.steps, result.reached, result.valid,
         result.n_problems);
  free(steps);

  /* Batched forecast of three candidate targets. */
  FsnFootstep candidates[3] = {{0.0, 0.0, 0.0, FSN_FOOT_RIGHT},
                               {0.5, -0.5, 90.0 * deg, FSN_FOOT_LEFT},
                               {-1.0, 0.4, -30.0 * deg, FSN_FOOT_RIGHT}};
  double est[3], q[3];
  size_t best = SIZE_MAX;
  CHECK(fsn_forecast(planner, start, candidates, 3, obstacles, 1, est, q, &best));
  printf("forecast %.17g %.17g %.17g best %zu\n", est[0], est[1], est[2], best);

  /* Bad input: an error status and the library's message, never a crash. */
  FsnCircle bad = {0.0, 0.0, -1.0};
  s = fsn_plan(planner, start, target, &bad, 1, NULL, NULL, 0, &result);
  printf("error %d %s\n", (int)s, fsn_last_error());

  fsn_planner_free(planner);
  return s == FSN_STATUS_INVALID_INPUT ? 0 : 1;
}
