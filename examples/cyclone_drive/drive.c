/* cyclone_drive: a drive node for Iterum in C against Cyclone DDS, written from
 * docs/PLANT-PROTOCOL.md (node protocol version 3). The hardware is behind drive_io.h;
 * this file is the protocol: join a run (section 2), run its trials in lockstep or in
 * real time (section 3), hold and then go to the safe state when the controller falls
 * silent (section 4), end (section 7). drive_dds.c has the DDS entities and the status.
 *
 *   cyclone_drive --domain N [--realtime] [--fifo-priority P] [--stall-timeout-s S]
 *                 [--join-timeout-s S] [--interface ADDR]
 */
#define _GNU_SOURCE
#include <errno.h>
#include <math.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

#include "drive_dds.h"
#include "drive_io.h"

typedef struct options {
  int domain;
  bool realtime;          /* experiment.timing of the config: RunControl does not carry it */
  int fifo_priority;      /* real time: SCHED_FIFO priority of the process (realtime.fifo_priority) */
  double stall_s;         /* dds.stall_timeout_s of the config */
  double join_s;          /* how long to wait for each step of the join */
  const char* interface;  /* UDP on this address only (unless CYCLONEDDS_URI is set) */
} options;

typedef struct run {
  uint64_t id;
  unsigned trials, samples, axes;
  double h;
} run;

static drive_node g_node; /* large (the loop histograms): not on the stack */
static loop_histogram g_run_loop;

static void on_signal(int sig) {
  (void)sig;
  atomic_store(&g_node.stop, true);
}

/* Fails the run: the safe state, NODE_FAILED with why, a word on stderr. Returns 1. */
static int fail(drive_node* n, const char* why) {
  drive_safe_state();
  fprintf(stderr, "cyclone_drive: %s\n", why);
  drive_status_publish(n, iterum_msg_NODE_FAILED, why);
  dds_wait_for_acks(n->status_w, DDS_SECS(2));
  return 1;
}

static int usage(const char* why) {
  fprintf(stderr,
          "cyclone_drive: %s\n"
          "usage: cyclone_drive --domain N [--realtime] [--fifo-priority P] [--stall-timeout-s S] "
          "[--join-timeout-s S] [--interface ADDR]\n",
          why);
  return 2;
}

static int parse(int argc, char** argv, options* o) {
  *o = (options){-1, false, 40, 10.0, 60.0, "127.0.0.1"};
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : NULL;
    char* end = NULL;
    if (strcmp(a, "--realtime") == 0) {
      o->realtime = true;
      continue;
    }
    if (!v) return usage("an option without its value");
    ++i;
    if (strcmp(a, "--domain") == 0) {
      const long d = strtol(v, &end, 10);
      if (*end || d < 0 || d > 232) return usage("--domain: a DDS domain id, 0 to 232");
      o->domain = (int)d;
    } else if (strcmp(a, "--stall-timeout-s") == 0 || strcmp(a, "--join-timeout-s") == 0) {
      const double s = strtod(v, &end);
      if (*end || !(s > 0.0)) return usage("a timeout is a positive number of seconds");
      *(a[2] == 's' ? &o->stall_s : &o->join_s) = s;
    } else if (strcmp(a, "--fifo-priority") == 0) {
      const long p = strtol(v, &end, 10);
      if (*end || p < 1 || p > 98) return usage("--fifo-priority: 1 to 98");
      o->fifo_priority = (int)p;
    } else if (strcmp(a, "--interface") == 0) {
      o->interface = v;
    } else {
      return usage("unknown option");
    }
  }
  return o->domain < 0 ? usage("--domain is required") : 0;
}

/* --- section 2: joining a run ------------------------------------------------------------ */

/* Waits up to `seconds` for `done` (polled every 10 ms); 0, or -1 if it timed out or the
 * node was stopped. */
typedef bool (*condition)(drive_node* n, void* arg);
static int wait_until(drive_node* n, double seconds, condition done, void* arg) {
  const double until = drive_now_s() + seconds;
  while (!done(n, arg)) {
    if (atomic_load(&n->stop) || drive_now_s() > until) return -1;
    const struct timespec ten_ms = {0, 10000000L};
    nanosleep(&ten_ms, NULL);
  }
  return 0;
}

/* The newest RUN_START (step 2), copied into a `run`; why a run does not fit, in `refused`. */
typedef struct taking_run {
  run r;
  bool found;
  char refused[300];
} taking_run;

static bool run_started(drive_node* n, void* arg) {
  taking_run* t = arg;
  iterum_msg_RunControl rc;
  memset(&rc, 0, sizeof rc);
  void* samples[1] = {&rc};
  dds_sample_info_t info;
  const drive_info d = drive_describe();
  while (dds_take(n->run_control_r, samples, &info, 1, 1) > 0) {
    if (!info.valid_data || rc.command != iterum_msg_RUN_START) continue;
    t->found = true;
    t->r = (run){rc.run_id, rc.trials, rc.samples_per_trial, rc.axes, rc.sample_time_s};
    t->refused[0] = '\0';
    if (rc.protocol_version != iterum_msg_NODE_PROTOCOL_VERSION) {
      snprintf(t->refused, sizeof t->refused, "run %llu speaks node protocol version %u, this node version %u",
               (unsigned long long)rc.run_id, rc.protocol_version, (unsigned)iterum_msg_NODE_PROTOCOL_VERSION);
    } else if (rc.axes != d.axes) {
      snprintf(t->refused, sizeof t->refused, "run %llu has %u %s, this drive serves %zu",
               (unsigned long long)rc.run_id, rc.axes, rc.axes == 1 ? "axis" : "axes", d.axes);
    } else if (rc.trials == 0 || rc.samples_per_trial < 2) {
      snprintf(t->refused, sizeof t->refused, "run %llu has %u trials of %u samples: nothing to run",
               (unsigned long long)rc.run_id, rc.trials, rc.samples_per_trial);
    }
  }
  dds_sample_free(&rc, &iterum_msg_RunControl_desc, DDS_FREE_CONTENTS);
  return t->found;
}

static bool matched(drive_node* n, void* arg) {
  (void)arg;
  dds_publication_matched_status_t pm;
  dds_subscription_matched_status_t sm;
  dds_get_publication_matched_status(n->measurement_w, &pm);
  dds_get_subscription_matched_status(n->actuation_r, &sm);
  return pm.current_count > 0 && sm.current_count > 0;
}

/* Step 4: the run's controller in NODE_RUNNING; its participant and trial. */
typedef struct controller {
  dds_guid_t participant;
  unsigned trial;
  bool found;
} controller;

static bool controller_running(drive_node* n, void* arg) {
  controller* c = arg;
  iterum_msg_NodeStatus s;
  memset(&s, 0, sizeof s);
  void* samples[1] = {&s};
  dds_sample_info_t info;
  while (!c->found && dds_take(n->status_r, samples, &info, 1, 1) > 0) {
    if (!info.valid_data || strcmp(s.role, "controller") != 0 || s.run_id != n->run_id ||
        s.state != iterum_msg_NODE_RUNNING) {
      continue;
    }
    /* The sample's publication handle names the writer; its participant is the controller's. */
    dds_builtintopic_endpoint_t* w = dds_get_matched_publication_data(n->status_r, info.publication_handle);
    if (!w) continue;
    c->participant = w->participant_key;
    c->trial = s.trial;
    c->found = true;
    dds_builtintopic_free_endpoint(w);
  }
  dds_sample_free(&s, &iterum_msg_NodeStatus_desc, DDS_FREE_CONTENTS);
  return c->found;
}

/* Step 5: the measurement writer has matched a reader of that participant. */
static bool reaches_controller(drive_node* n, void* arg) {
  const controller* c = arg;
  dds_instance_handle_t readers[64];
  const dds_return_t count = dds_get_matched_subscriptions(n->measurement_w, readers, 64);
  for (dds_return_t i = 0; i < count && i < 64; ++i) {
    dds_builtintopic_endpoint_t* r = dds_get_matched_subscription_data(n->measurement_w, readers[i]);
    if (!r) continue;
    const bool same = memcmp(&r->participant_key, &c->participant, sizeof c->participant) == 0;
    dds_builtintopic_free_endpoint(r);
    if (same) return true;
  }
  return false;
}

/* Sections 2.2-2.6; returns 0 with the run in *r, -1 if stopped, or the exit code. */
static int join(drive_node* n, const options* o, run* r) {
  char why[400];
  taking_run t = {0};
  if (wait_until(n, o->join_s, run_started, &t) != 0) {
    if (atomic_load(&n->stop)) return -1;
    snprintf(why, sizeof why, "no run start from the supervisor within %.0f s (DDS domain %d)", o->join_s, o->domain);
    return fail(n, why);
  }
  *r = t.r;
  drive_status_adopt(n, r->id, r->trials, r->samples);
  if (t.refused[0]) return fail(n, t.refused);
  if (drive_open(r->h, why, sizeof why) != 0) {
    char refused[500];
    snprintf(refused, sizeof refused, "run %llu: %s", (unsigned long long)r->id, why);
    return fail(n, refused);
  }
  fprintf(stderr, "cyclone_drive: joined run %llu on DDS domain %d: %u trials of %u samples, %u axes, h = %g s, %s\n",
          (unsigned long long)r->id, o->domain, r->trials, r->samples, r->axes, r->h,
          o->realtime ? "real time" : "lockstep");
  if (wait_until(n, o->join_s, matched, NULL) != 0) {
    if (atomic_load(&n->stop)) return -1;
    snprintf(why, sizeof why, "no controller matched the measurement and actuation topics within %.0f s", o->join_s);
    return fail(n, why);
  }
  controller c = {0};
  if (wait_until(n, o->join_s, controller_running, &c) != 0) {
    if (atomic_load(&n->stop)) return -1;
    snprintf(why, sizeof why, "no running controller of run %llu within %.0f s", (unsigned long long)r->id, o->join_s);
    return fail(n, why);
  }
  if (c.trial > 1) {
    snprintf(why, sizeof why,
             "the controller resumes the run at trial %u: a new drive node cannot join a run in progress (its state is lost)",
             c.trial);
    return fail(n, why);
  }
  if (wait_until(n, o->join_s, reaches_controller, &c) != 0) {
    if (atomic_load(&n->stop)) return -1;
    snprintf(why, sizeof why, "the controller's measurement reader did not match within %.0f s", o->join_s);
    return fail(n, why);
  }
  atomic_store(&n->trial, 0);
  drive_status_publish(n, iterum_msg_NODE_RUNNING, NULL);
  return 0;
}

/* --- section 3: trials, steps and samples ------------------------------------------------ */

/* One trial's servo state: what was applied, the trial's counters, the buffers (sized once:
 * the servo path allocates nothing). */
typedef struct servo {
  const run* r;
  double y[iterum_msg_MAX_AXES], applied[iterum_msg_MAX_AXES], u[iterum_msg_MAX_AXES];
  unsigned saturated, end_stop, held;
  iterum_msg_Measurement m;
  iterum_msg_Actuation a;
  double a_buffer[iterum_msg_MAX_AXES];
  double sent_s; /* when the measurement went out */
  char why[300];
} servo;

static void servo_init(servo* s, const run* r) {
  memset(s, 0, sizeof *s);
  s->r = r;
  s->m.run_id = r->id;
  s->m.first_axis = 0; /* this node serves every axis: output[i] is axis i's (protocol v3) */
  s->m.output = (dds_sequence_double){iterum_msg_MAX_AXES, r->axes, s->y, false};
  s->m.applied_input = (dds_sequence_double){iterum_msg_MAX_AXES, r->axes, s->applied, false};
  /* Taken samples are read into this buffer (large enough: never reallocated). */
  s->a.input = (dds_sequence_double){iterum_msg_MAX_AXES, 0, s->a_buffer, false};
}

/* Reads the sensors and publishes measurement k; 0, or -1 with why. */
static int publish_measurement(drive_node* n, servo* s, unsigned trial, unsigned k) {
  if (k == 0) memset(s->applied, 0, sizeof s->applied); /* nothing applied yet in this trial */
  if (drive_read(s->y, s->r->axes, s->why, sizeof s->why) != 0) return -1;
  s->m.trial = trial;
  s->m.step = k;
  s->m.held_actuations = s->held;
  s->m.saturated = s->saturated;
  s->m.end_stop = s->end_stop;
  s->sent_s = drive_now_s();
  const dds_return_t rc = dds_write(n->measurement_w, &s->m);
  if (rc != DDS_RETCODE_OK) {
    snprintf(s->why, sizeof s->why, "cannot publish measurement %u of trial %u: %s (the controller acknowledges nothing)",
             k, trial, dds_strretcode(rc));
    return -1;
  }
  atomic_store(&n->step, k);
  return 0;
}

/* Takes what the actuation reader holds; true if the awaited actuation (trial, step k)
 * was among it, its input then in s->u. Anything else is dropped and counted. */
static bool take_actuation(drive_node* n, servo* s, unsigned trial, unsigned k, bool* got) {
  void* samples[1] = {&s->a};
  dds_sample_info_t info;
  while (dds_take(n->actuation_r, samples, &info, 1, 1) > 0) {
    if (!info.valid_data) continue;
    bool ok = !*got && s->a.run_id == s->r->id && s->a.trial == trial && s->a.step == k &&
              s->a.input._length == s->r->axes;
    for (uint32_t i = 0; ok && i < s->a.input._length; ++i) ok = isfinite(s->a.input._buffer[i]);
    if (!ok) {
      atomic_fetch_add(&n->dropped, 1);
      continue;
    }
    memcpy(s->u, s->a.input._buffer, s->r->axes * sizeof(double));
    *got = true;
    const double us = 1e6 * (drive_now_s() - s->sent_s);
    loop_record(&g_run_loop, us);
    drive_status_loop(n, us);
  }
  return *got;
}

static int apply(servo* s) {
  return drive_write(s->u, s->r->axes, s->applied, &s->saturated, &s->end_stop, s->why, sizeof s->why);
}

static int begin_trial(drive_node* n, servo* s, unsigned trial) {
  atomic_store(&n->trial, trial);
  atomic_store(&n->step, 0);
  s->saturated = s->end_stop = s->held = 0;
  return drive_reset(s->why, sizeof s->why);
}

static int controller_lost(drive_node* n, unsigned trial, unsigned k, double stall_s) {
  char why[300];
  snprintf(why, sizeof why,
           "no actuation from the controller (trial %u, step %u) within %g s: controller presumed dead, input set to "
           "zero (safe state)",
           trial, k, stall_s);
  return fail(n, why);
}

/* The controller's actuation writer has left (its node stopped: an interrupted run sends no
 * RUN_STOP); a killed one leaves when its lease ends. */
static bool controller_left(drive_node* n) {
  dds_subscription_matched_status_t sm;
  return dds_get_subscription_matched_status(n->actuation_r, &sm) == DDS_RETCODE_OK && sm.current_count == 0;
}

static int controller_gone(drive_node* n, unsigned trial, unsigned k) {
  char why[300];
  snprintf(why, sizeof why,
           "the controller left the run (trial %u, step %u): its actuation writer is gone; input set to zero (safe "
           "state)",
           trial, k);
  return fail(n, why);
}

/* Lockstep: the data sets the pace; every step waits for its actuation (at most stall_s). */
static int run_lockstep(drive_node* n, servo* s, const options* o) {
  for (unsigned trial = 1; trial <= s->r->trials; ++trial) {
    if (begin_trial(n, s, trial) != 0) return fail(n, s->why);
    for (unsigned k = 0; k < s->r->samples; ++k) {
      if (publish_measurement(n, s, trial, k) != 0) return fail(n, s->why);
      bool got = false;
      const double until = drive_now_s() + o->stall_s;
      while (!take_actuation(n, s, trial, k, &got)) {
        if (atomic_load(&n->stop)) return -1;
        const double left = until - drive_now_s();
        if (left <= 0.0) return controller_lost(n, trial, k, o->stall_s);
        if (controller_left(n)) return controller_gone(n, trial, k);
        dds_waitset_wait(n->actuation_ws, NULL, 0, DDS_MSECS(100) < (dds_duration_t)(1e9 * left)
                                                       ? DDS_MSECS(100)
                                                       : (dds_duration_t)(1e9 * left));
      }
      if (k + 1 < s->r->samples && apply(s) != 0) return fail(n, s->why); /* the last answer is not applied */
    }
  }
  return 0;
}

static void add_s(struct timespec* t, double s) {
  const long long ns = (long long)t->tv_nsec + (long long)llround(s * 1e9);
  t->tv_sec += (time_t)(ns / 1000000000LL);
  t->tv_nsec = (long)(ns % 1000000000LL);
}

static double to_s(const struct timespec* t) { return (double)t->tv_sec + 1e-9 * (double)t->tv_nsec; }

/* Real time: the node is the clock master. Measurement k goes out at tick k; the actuation
 * of step k counts if it was taken by tick k+1, where it is written to the amplifiers (a
 * late one: the previous input is held and counted). */
static int run_realtime(drive_node* n, servo* s, const options* o) {
  const long max_late = lround(o->stall_s / s->r->h) > 1 ? lround(o->stall_s / s->r->h) : 1;
  long late_in_a_row = 0;
  struct timespec tick;
  clock_gettime(CLOCK_MONOTONIC, &tick);
  for (unsigned trial = 1; trial <= s->r->trials; ++trial) {
    if (begin_trial(n, s, trial) != 0) return fail(n, s->why);
    for (unsigned k = 0; k < s->r->samples; ++k) {
      if (publish_measurement(n, s, trial, k) != 0) return fail(n, s->why);
      add_s(&tick, s->r->h); /* this step's deadline: the next tick */
      bool got = false;
      for (;;) {
        take_actuation(n, s, trial, k, &got);
        const double left = to_s(&tick) - drive_now_s();
        if (got || left <= 0.0) break;
        dds_waitset_wait(n->actuation_ws, NULL, 0, (dds_duration_t)(1e9 * left));
      }
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &tick, NULL) == EINTR) {
        if (atomic_load(&n->stop)) return -1;
      }
      take_actuation(n, s, trial, k, &got); /* a last look: what arrived by the tick counts */
      if (atomic_load(&n->stop)) return -1;
      if (got) {
        late_in_a_row = 0;
      } else {
        ++s->held; /* the amplifier holds the previous input, as a DAC does */
        atomic_fetch_add(&n->held_total, 1);
        if (++late_in_a_row > max_late) return controller_lost(n, trial, k, o->stall_s);
        if (controller_left(n)) return controller_gone(n, trial, k);
      }
      if (k + 1 < s->r->samples && apply(s) != 0) return fail(n, s->why);
    }
  }
  return 0;
}

/* --- section 7: the end -------------------------------------------------------------------- */
static int finish(drive_node* n, const run* r, bool realtime) {
  char line[300];
  snprintf(line, sizeof line,
           "cyclone_drive: loop (measurement -> actuation) p50 %.0f us, p99 %.0f us, max %.0f us over %llu steps; "
           "%llu actuations held, %llu dropped",
           loop_quantile(&g_run_loop, 0.5), loop_quantile(&g_run_loop, 0.99), g_run_loop.max_us,
           (unsigned long long)g_run_loop.count, realtime ? (unsigned long long)atomic_load(&n->held_total) : 0ULL,
           (unsigned long long)atomic_load(&n->dropped));
  fprintf(stderr, "%s\n", line);
  drive_event(n, r->trials, line);
  drive_safe_state();
  atomic_store(&n->trial, r->trials);
  drive_status_publish(n, iterum_msg_NODE_DONE, line);
  dds_wait_for_acks(n->measurement_w, DDS_SECS(2)); /* the controller has the last measurement */
  dds_wait_for_acks(n->event_w, DDS_SECS(2));
  dds_wait_for_acks(n->status_w, DDS_SECS(1));
  return 0;
}

/* Real time: the servo path must not wait behind the machine's other work. Memory locked
 * and SCHED_FIFO for the process before DDS starts, so Cyclone's receive threads inherit
 * the priority (the status thread lowers itself by one), as Iterum's nodes do. */
static void prepare_realtime(int priority) {
  const bool locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  struct sched_param sp = {.sched_priority = priority};
  const bool fifo = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
  fprintf(stderr, "cyclone_drive: real time: %s, %s\n", locked ? "memory locked" : "warning: mlockall failed",
          fifo ? "SCHED_FIFO" : "warning: SCHED_FIFO not permitted, running SCHED_OTHER");
}

int main(int argc, char** argv) {
  options o;
  const int bad = parse(argc, argv, &o);
  if (bad) return bad;
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);

  if (o.realtime) prepare_realtime(o.fifo_priority);
  drive_node* n = &g_node;
  if (drive_dds_open(n, o.domain, o.interface) != 0) return 1;
  const drive_info d = drive_describe();
  if (drive_status_start(n, d.unit) != 0) return 1;
  drive_status_publish(n, iterum_msg_NODE_STARTING, NULL); /* 2.1: announce at once */

  run r;
  int rc = join(n, &o, &r);
  if (rc == 0) {
    static servo s; /* the servo buffers: not on the stack */
    servo_init(&s, &r);
    rc = o.realtime ? run_realtime(n, &s, &o) : run_lockstep(n, &s, &o);
    if (rc == 0) rc = finish(n, &r, o.realtime);
  }
  if (rc < 0) { /* stopped: RUN_STOP or a signal */
    drive_safe_state();
    const bool asked = atomic_load(&n->stop_asked);
    drive_status_publish(n, asked ? iterum_msg_NODE_DONE : iterum_msg_NODE_FAILED,
                         asked ? "stopped by the supervisor (RUN_STOP)" : "interrupted");
    dds_wait_for_acks(n->status_w, DDS_SECS(1));
    fprintf(stderr, "cyclone_drive: %s\n", asked ? "stopped by the supervisor (RUN_STOP)" : "interrupted");
    rc = asked ? 0 : 130;
  }
  drive_status_stop(n);
  drive_close();
  drive_dds_close(n);
  return rc;
}
