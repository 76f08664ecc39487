/* The simulated drive of drive_io.c against hand-computed responses: held at a constant
 * command from rest, an exactly integrated second-order axis follows the continuous step
 * response y(t) = u (1 - e^{-s t} (cos(wd t) + s / wd sin(wd t))), s = zeta w,
 * wd = w sqrt(1 - zeta^2), at every sample; the command is clipped at 20 mm. */
#include <math.h>
#include <stdio.h>

#include "drive_io.h"

static int failures = 0;
#define CHECK(cond, ...)                    \
  do {                                      \
    if (!(cond)) {                          \
      fprintf(stderr, "FAIL: " __VA_ARGS__); \
      fprintf(stderr, "\n");                \
      ++failures;                           \
    }                                       \
  } while (0)

static double step_response(double w, double zeta, double t) {
  const double s = zeta * w, wd = w * sqrt(1.0 - zeta * zeta);
  return 1.0 - exp(-s * t) * (cos(wd * t) + s / wd * sin(wd * t));
}

int main(void) {
  char why[200];
  const double h = 0.002;
  const double w[2] = {60.0, 90.0}, zeta[2] = {0.7, 0.3};
  CHECK(drive_describe().axes == 2, "two axes");
  CHECK(drive_open(0.5, why, sizeof why) != 0, "a 0.5 s period is refused");
  CHECK(drive_open(h, why, sizeof why) == 0, "opens at 2 ms: %s", why);

  double y[2], applied[2];
  unsigned saturated = 0, end_stop = 0;
  const double u[2] = {1.5, -2.0};
  double worst = 0.0;
  for (int k = 1; k <= 1000; ++k) {  /* 2 s: both axes settle */
    CHECK(drive_write(u, 2, applied, &saturated, &end_stop, why, sizeof why) == 0, "write");
    CHECK(drive_read(y, 2, why, sizeof why) == 0, "read");
    for (int a = 0; a < 2; ++a) {
      const double e = fabs(y[a] - u[a] * step_response(w[a], zeta[a], k * h));
      if (e > worst) worst = e;
    }
  }
  CHECK(worst < 1e-12, "exact step response at every sample (worst error %g mm)", worst);
  CHECK(fabs(y[0] - 1.5) < 1e-6 && fabs(y[1] + 2.0) < 1e-6, "unit DC gain (%g, %g)", y[0], y[1]);
  CHECK(saturated == 0 && end_stop == 0, "no limit hit");
  CHECK(applied[0] == 1.5 && applied[1] == -2.0, "applied as commanded");

  const double big[2] = {25.0, -30.0};
  CHECK(drive_write(big, 2, applied, &saturated, &end_stop, why, sizeof why) == 0, "write");
  CHECK(applied[0] == 20.0 && applied[1] == -20.0, "clipped at +-20 mm (%g, %g)", applied[0], applied[1]);
  CHECK(saturated == 2, "two clipped values counted (%u)", saturated);

  CHECK(drive_reset(why, sizeof why) == 0, "reset");
  CHECK(drive_read(y, 2, why, sizeof why) == 0 && y[0] == 0.0 && y[1] == 0.0, "at the origin after a reset");
  CHECK(drive_read(y, 3, why, sizeof why) != 0, "three axes are refused");

  /* A square wave of +-20 mm at axis y's resonance (half period pi / wd, 18 samples)
   * pumps it past its 40 mm stop: the stop holds it there, and says so. */
  double y_max = 0.0;
  end_stop = 0;
  for (int k = 0; k < 1000; ++k) {
    const double square[2] = {0.0, (k / 18) % 2 ? -20.0 : 20.0};
    drive_write(square, 2, applied, &saturated, &end_stop, why, sizeof why);
    drive_read(y, 2, why, sizeof why);
    if (fabs(y[1]) > y_max) y_max = fabs(y[1]);
  }
  CHECK(end_stop > 0, "the resonant axis reached its stop");
  CHECK(y_max == 40.0, "and rested at 40 mm, never beyond (max %g mm)", y_max);

  if (failures) return 1;
  printf("drive_io: exact step response (worst %.1e mm), unit DC gain, clip at 20 mm, end stop at 40 mm (%u samples): ok\n", worst, end_stop);
  return 0;
}
