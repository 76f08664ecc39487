/* A simulated drive behind drive_io.h: a two-axis positioning stage whose axes each run
 * their own position loop, so from the position command u (mm) to the measured position
 * y (mm) an axis is a second-order system
 *
 *     y'' + 2 zeta w y' + w^2 y = w^2 u        (G(s) = w^2 / (s^2 + 2 zeta w s + w^2))
 *
 * integrated exactly over each period with the input held (zero-order hold): the same
 * model drive.yaml gives Iterum (plant.model), so the model-based law learns on an exact
 * model. The command is limited to +-kInputMaxMm (the drive clips it), and the stage
 * stops at +-kEndStopMm. Replace this file with the real drive's I/O. */
#include "drive_io.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

enum { kAxes = 2 };
static const double kNaturalFrequencyRadS[kAxes] = {60.0, 90.0};  /* x: well damped; y: livelier */
static const double kDamping[kAxes] = {0.7, 0.3};
static const double kInputMaxMm = 20.0;  /* plant.limits.input_max in drive.yaml */
static const double kEndStopMm = 40.0;

/* Per axis: x[k+1] = Phi x[k] + Gamma u[k], x = (position, velocity). */
typedef struct axis_state {
  double phi[2][2];
  double gamma[2];
  double x[2];
} axis_state;

static axis_state g_axis[kAxes];

drive_info drive_describe(void) {
  drive_info d = {kAxes, 1e-4, 0.01, "mm"};
  return d;
}

/* Phi = e^{Ah} and Gamma = A^-1 (Phi - I) B of A = [0 1; -w^2 -2 zeta w], B = [0; w^2],
 * in closed form for 0 < zeta < 1: e^{At} = e^{-s t} (cos(wd t) I + sin(wd t)/wd (A + s I)),
 * s = zeta w, wd = w sqrt(1 - zeta^2). */
static void discretize(axis_state* ax, double w, double zeta, double h) {
  const double s = zeta * w, wd = w * sqrt(1.0 - zeta * zeta);
  const double e = exp(-s * h), c = cos(wd * h), sn = sin(wd * h) / wd;
  const double a[2][2] = {{0.0, 1.0}, {-w * w, -2.0 * zeta * w}};
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) ax->phi[i][j] = e * ((i == j ? c : 0.0) + sn * (a[i][j] + (i == j ? s : 0.0)));
  }
  /* (Phi - I) B = w^2 (Phi[0][1], Phi[1][1] - 1); A^-1 = [-2 zeta / w, -1 / w^2; 1, 0]. */
  const double pb0 = w * w * ax->phi[0][1], pb1 = w * w * (ax->phi[1][1] - 1.0);
  ax->gamma[0] = -2.0 * zeta / w * pb0 - pb1 / (w * w);
  ax->gamma[1] = pb0;
}

int drive_open(double sample_time_s, char* why, size_t why_size) {
  const drive_info d = drive_describe();
  if (!(sample_time_s >= d.min_sample_time_s && sample_time_s <= d.max_sample_time_s)) {
    snprintf(why, why_size, "sample time %g s: this drive runs at %g to %g s", sample_time_s, d.min_sample_time_s,
             d.max_sample_time_s);
    return -1;
  }
  for (int a = 0; a < kAxes; ++a) discretize(&g_axis[a], kNaturalFrequencyRadS[a], kDamping[a], sample_time_s);
  return drive_reset(why, why_size);
}

int drive_reset(char* why, size_t why_size) {
  (void)why;
  (void)why_size;
  for (int a = 0; a < kAxes; ++a) memset(g_axis[a].x, 0, sizeof g_axis[a].x);  /* at rest at the origin */
  return 0;
}

int drive_read(double* y, size_t axes, char* why, size_t why_size) {
  if (axes != kAxes) {
    snprintf(why, why_size, "read of %zu axes: this drive has %d", axes, kAxes);
    return -1;
  }
  for (int a = 0; a < kAxes; ++a) y[a] = g_axis[a].x[0];
  return 0;
}

int drive_write(const double* u, size_t axes, double* applied, unsigned* saturated, unsigned* end_stop, char* why,
                size_t why_size) {
  if (axes != kAxes) {
    snprintf(why, why_size, "write of %zu axes: this drive has %d", axes, kAxes);
    return -1;
  }
  for (int a = 0; a < kAxes; ++a) {
    axis_state* ax = &g_axis[a];
    double v = u[a];
    if (fabs(v) > kInputMaxMm) {
      v = copysign(kInputMaxMm, v);
      ++*saturated;
    }
    applied[a] = v;
    const double p = ax->phi[0][0] * ax->x[0] + ax->phi[0][1] * ax->x[1] + ax->gamma[0] * v;
    const double q = ax->phi[1][0] * ax->x[0] + ax->phi[1][1] * ax->x[1] + ax->gamma[1] * v;
    ax->x[0] = p;
    ax->x[1] = q;
    if (fabs(ax->x[0]) > kEndStopMm) {  /* the stop takes the motion: the axis rests there */
      ax->x[0] = copysign(kEndStopMm, ax->x[0]);
      ax->x[1] = 0.0;
      ++*end_stop;
    }
  }
  return 0;
}

void drive_safe_state(void) {
  /* Simulated: nothing is driven between writes. A real drive disables its amplifiers
   * and applies its brakes here. */
}

void drive_close(void) {}
