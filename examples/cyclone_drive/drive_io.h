/* The drive's I/O: the only file a user replaces to put a real drive behind this node.
 *
 * drive.c calls these and nothing else of the hardware, like ros2_control's
 * hardware_interface::SystemInterface read()/write(). Here they simulate a two-axis
 * positioning stage (see drive_io.c); a real drive reads its encoders in drive_read(),
 * writes its amplifiers (DACs, fieldbus set-points) in drive_write() and homes in
 * drive_reset().
 *
 * Units are the plant's base units (docs/PLANT-PROTOCOL.md section 1): here the outputs
 * are positions in mm and the inputs position commands in mm. */
#ifndef ITERUM_CYCLONE_DRIVE_IO_H
#define ITERUM_CYCLONE_DRIVE_IO_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* What the drive is, for the join handshake: a run that does not fit is refused. */
typedef struct drive_info {
  size_t axes;               /* axes this drive serves (1 .. 16) */
  double min_sample_time_s;  /* the shortest period it can run at */
  double max_sample_time_s;  /* the longest */
  const char* unit;          /* the outputs' unit (NodeStatus.unit) */
} drive_info;

/* Opens the drive for a run of sample period h; returns 0, or -1 with why in `why`.
 * Called once, after the run was accepted. */
int drive_open(double sample_time_s, char* why, size_t why_size);

/* The drive's fixed facts (callable before drive_open). */
drive_info drive_describe(void);

/* Before every trial: back to where a trial starts (a real axis homes, or moves back
 * under its own control); the input is zero afterwards. Returns 0, or -1 with why. */
int drive_reset(char* why, size_t why_size);

/* The sensors: one output per axis, y[a] = y_a(t_k). Returns 0, or -1 with why. */
int drive_read(double* y, size_t axes, char* why, size_t why_size);

/* The amplifiers: u[a] is held from now for one period. The drive applies its own limits
 * and says what it applied (`applied`, after clipping) and whether it clipped or hit an
 * end stop (counts of axes, added to *saturated and *end_stop). A real drive writes and
 * returns at once; this simulation integrates the period here. Returns 0, or -1 with why. */
int drive_write(const double* u, size_t axes, double* applied, unsigned* saturated, unsigned* end_stop, char* why,
                size_t why_size);

/* The safe state: every axis' input zero (a real drive: amplifier disabled, brake on).
 * Must not fail; may be called at any time, more than once. */
void drive_safe_state(void);

/* The run is over (after drive_safe_state). */
void drive_close(void);

#ifdef __cplusplus
}
#endif
#endif
