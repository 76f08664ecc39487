/* The drive node's DDS side: participant, topics with the contract's QoS
 * (docs/PLANT-PROTOCOL.md section 1), the status heartbeat (section 5). */
#define _GNU_SOURCE
#include "drive_dds.h"

#include <math.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

double drive_now_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

void loop_record(loop_histogram* h, double us) {
  long b = us < 0.0 ? 0 : (long)us;
  if (b >= kLoopBins) b = kLoopBins - 1;
  ++h->bins[b];
  ++h->count;
  if (us > h->max_us) h->max_us = us;
}

double loop_quantile(const loop_histogram* h, double q) {
  if (h->count == 0) return NAN;
  const uint64_t rank = (uint64_t)ceil(q * (double)h->count);
  uint64_t seen = 0;
  for (long b = 0; b < kLoopBins; ++b) {
    seen += h->bins[b];
    if (seen >= rank && seen > 0) return (double)b;
  }
  return h->max_us;
}

/* --- QoS: the table of section 1 ------------------------------------------------------ */
typedef enum { kServo, kLatched, kEvents } topic_kind;

static dds_qos_t* qos_of(topic_kind kind) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  /* Fast DDS 2.9 reads XCDR1 only; Cyclone 0.10 would offer XCDR2 for @final types. */
  const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(q, 1, xcdr1);
  dds_qset_destination_order(q, DDS_DESTINATIONORDER_BY_RECEPTION_TIMESTAMP);
  switch (kind) {
    case kServo:
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
      dds_qset_resource_limits(q, 4096, 1, 4096);
      break;
    case kLatched:
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 4);
      dds_qset_resource_limits(q, 64, 16, 4);
      break;
    case kEvents:
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
      dds_qset_resource_limits(q, 64, DDS_LENGTH_UNLIMITED, 64);
      break;
  }
  return q;
}

static dds_entity_t endpoint(drive_node* n, const char* topic_name, const dds_topic_descriptor_t* type,
                             topic_kind kind, bool writer) {
  dds_qos_t* q = qos_of(kind);
  dds_entity_t t = dds_create_topic(n->participant, type, topic_name, q, NULL);
  dds_entity_t e = t < 0 ? t : writer ? dds_create_writer(n->participant, t, q, NULL)
                                      : dds_create_reader(n->participant, t, q, NULL);
  dds_delete_qos(q);
  if (e < 0) fprintf(stderr, "cyclone_drive: %s on %s: %s\n", writer ? "writer" : "reader", topic_name, dds_strretcode(e));
  return e;
}

/* Section 1, "Domain and network": UDP on one interface, fast repair (Iterum's writers
 * heartbeat every 10 ms and NACK at once), announcements every second with a 10 s lease.
 * SPDP multicast stays on that interface (Linux' loopback has no MULTICAST flag, hence
 * multicast="true"); the peer list reaches the other participants on it by unicast too. */
static const char* kDomainConfig =
    "<CycloneDDS><Domain id=\"any\">"
    "<General><Interfaces><NetworkInterface address=\"%s\" multicast=\"true\"/></Interfaces>"
    "<AllowMulticast>spdp</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>"
    "<Peers><Peer Address=\"%s\"/></Peers>"
    "<SPDPInterval>1s</SPDPInterval><LeaseDuration>10s</LeaseDuration></Discovery>"
    "<Internal><HeartbeatInterval min=\"5ms\" minsched=\"10ms\">10ms</HeartbeatInterval>"
    "<NackDelay>0ms</NackDelay></Internal>"
    "</Domain></CycloneDDS>";

int drive_dds_open(drive_node* n, int domain, const char* interface_address) {
  const char* uri = getenv("CYCLONEDDS_URI");
  if (!uri || !*uri) {
    char xml[1024];
    snprintf(xml, sizeof xml, kDomainConfig, interface_address, interface_address);
    const dds_entity_t d = dds_create_domain((dds_domainid_t)domain, xml);
    if (d < 0) {
      fprintf(stderr, "cyclone_drive: DDS domain %d: %s\n", domain, dds_strretcode(d));
      return -1;
    }
  }
  n->participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (n->participant < 0) {
    fprintf(stderr, "cyclone_drive: participant on DDS domain %d: %s\n", domain, dds_strretcode(n->participant));
    return -1;
  }
  n->run_control_r = endpoint(n, "iterum/run_control", &iterum_msg_RunControl_desc, kLatched, false);
  n->status_r = endpoint(n, "iterum/node_status", &iterum_msg_NodeStatus_desc, kLatched, false);
  n->status_w = endpoint(n, "iterum/node_status", &iterum_msg_NodeStatus_desc, kLatched, true);
  n->measurement_w = endpoint(n, "iterum/measurement", &iterum_msg_Measurement_desc, kServo, true);
  n->actuation_r = endpoint(n, "iterum/actuation", &iterum_msg_Actuation_desc, kServo, false);
  n->event_w = endpoint(n, "iterum/run_event", &iterum_msg_RunEvent_desc, kEvents, true);
  if (n->run_control_r < 0 || n->status_r < 0 || n->status_w < 0 || n->measurement_w < 0 || n->actuation_r < 0 ||
      n->event_w < 0) {
    return -1;
  }
  n->actuation_ws = dds_create_waitset(n->participant);
  dds_set_status_mask(n->actuation_r, DDS_DATA_AVAILABLE_STATUS);
  if (n->actuation_ws < 0 || dds_waitset_attach(n->actuation_ws, n->actuation_r, 0) < 0) {
    fprintf(stderr, "cyclone_drive: cannot wait on the actuation reader\n");
    return -1;
  }
  return 0;
}

void drive_dds_close(drive_node* n) {
  if (n->participant > 0) dds_delete(n->participant);
  n->participant = 0;
}

/* --- status ----------------------------------------------------------------------------- */
static void fill_and_write(drive_node* n) { /* with status_m held */
  n->status.run_id = n->run_id;
  n->status.trial = atomic_load(&n->trial);
  n->status.step = atomic_load(&n->step);
  n->status.dropped = atomic_load(&n->dropped);
  n->status.held_actuations = atomic_load(&n->held_total);
  dds_write(n->status_w, &n->status);
}

void drive_status_publish(drive_node* n, iterum_msg_NodeState state, const char* message) {
  pthread_mutex_lock(&n->status_m);
  n->status.state = state;
  snprintf(n->message, sizeof n->message, "%s", message ? message : "");
  fill_and_write(n);
  pthread_mutex_unlock(&n->status_m);
}

void drive_status_adopt(drive_node* n, uint64_t run_id, unsigned trials, unsigned samples_per_trial) {
  pthread_mutex_lock(&n->status_m);
  n->run_id = run_id;
  n->status.trials = trials;
  n->status.samples_per_trial = samples_per_trial;
  pthread_mutex_unlock(&n->status_m);
}

void drive_status_loop(drive_node* n, double us) {
  pthread_mutex_lock(&n->status_m);
  loop_record(&n->period, us);
  pthread_mutex_unlock(&n->status_m);
}

/* RUN_STOP of our run: stop now (section 7). */
static void watch_run_control(drive_node* n, uint64_t run) {
  iterum_msg_RunControl rc;
  memset(&rc, 0, sizeof rc);
  void* samples[1] = {&rc};
  dds_sample_info_t info;
  while (dds_take(n->run_control_r, samples, &info, 1, 1) > 0) {
    if (info.valid_data && rc.command == iterum_msg_RUN_STOP && rc.run_id == run) {
      atomic_store(&n->stop_asked, true);
      atomic_store(&n->stop, true);
    }
  }
  dds_sample_free(&rc, &iterum_msg_RunControl_desc, DDS_FREE_CONTENTS);
}

static void* heartbeat_main(void* arg) {
  drive_node* n = arg;
  int policy;
  struct sched_param sp;
  if (pthread_getschedparam(pthread_self(), &policy, &sp) == 0 && policy == SCHED_FIFO && sp.sched_priority > 1) {
    --sp.sched_priority; /* below the servo path */
    pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  }
  struct timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (;;) {
    next.tv_nsec += 500000000L;
    if (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL) != 0) {
    }
    pthread_mutex_lock(&n->status_m);
    const bool running = n->heartbeat_running;
    const uint64_t run = n->run_id;
    if (running) {
      n->status.loop_p50_us = loop_quantile(&n->period, 0.5);
      n->status.loop_p99_us = loop_quantile(&n->period, 0.99);
      n->status.loop_max_us = n->period.count ? n->period.max_us : NAN;
      memset(&n->period, 0, sizeof n->period);
      fill_and_write(n);
    }
    pthread_mutex_unlock(&n->status_m);
    if (!running) return NULL;
    if (run != 0) watch_run_control(n, run);
  }
}

int drive_status_start(drive_node* n, const char* unit) {
  pthread_mutex_init(&n->status_m, NULL);
  gethostname(n->host, sizeof n->host - 1);
  memset(&n->status, 0, sizeof n->status);
  n->status.role = "plant";
  n->status.host = n->host;
  n->status.pid = (uint32_t)getpid();
  n->status.state = iterum_msg_NODE_STARTING;
  n->status.e_max = NAN; /* the supervisor's */
  n->status.e_rms = NAN;
  n->status.unit = (char*)unit;
  n->status.loop_p50_us = n->status.loop_p99_us = n->status.loop_max_us = NAN;
  n->status.message = n->message;
  n->heartbeat_running = true;
  if (pthread_create(&n->heartbeat, NULL, heartbeat_main, n) != 0) {
    n->heartbeat_running = false;
    fprintf(stderr, "cyclone_drive: cannot start the status thread\n");
    return -1;
  }
  return 0;
}

void drive_status_stop(drive_node* n) {
  pthread_mutex_lock(&n->status_m);
  const bool was = n->heartbeat_running;
  n->heartbeat_running = false;
  pthread_mutex_unlock(&n->status_m);
  if (was) pthread_join(n->heartbeat, NULL);
}

void drive_event(drive_node* n, unsigned trial, const char* text) {
  iterum_msg_RunEvent e;
  e.run_id = n->run_id;
  e.role = "plant";
  e.trial = trial;
  e.kind = iterum_msg_EVENT_LOOP_SUMMARY;
  e.text = (char*)text;
  dds_write(n->event_w, &e);
}
