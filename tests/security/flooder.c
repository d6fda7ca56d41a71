/* scole-flooder: an outsider built from idl/scole.idl and Cyclone DDS's C API alone (nothing of
 * the project's code), for the flood attacks. On DDS domain D, for run R, it writes samples of
 * one topic of the run with the run's run id, as fast as it can up to RATE samples a second,
 * for SECONDS seconds, then prints what it wrote as one JSON line.
 *
 * The samples look like the run's own: the flooder first waits (at most 3 s) for a sample of
 * the topic written by the run and copies it (its lengths: the design model's and the record
 * batches' sequences are the largest of a run), with the step moved up to 128 steps ahead of
 * the one seen; when none comes, it makes one with long sequences (`made`). With KEYS > 1 the
 * samples go to KEYS instances in turn (the run's own first): a topic keyed by run id alone
 * gets run ids "R~n" beside R, a Command the controller "C~n", a Status the component "C~n",
 * each with the run's run id (the instances a reader keeps).
 *
 * Topics: scole/plant_state, scole/measurement[/NODE], scole/command, scole/maneuver_command,
 * scole/actuator_force, scole/design_model, scole/shadow_command, scole/record/plant_state,
 * scole/record/actuator_force, scole/record/measurement, scole/status, scole/grant.
 * Usage: scole-flooder DOMAIN RUN_ID TOPIC RATE SECONDS [KEYS] */
#include <dds/dds.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "idl/cyclone/scole.h"

enum Kind { PLANT, MEAS, CMD, MAN, FORCE, DESIGN, BATCH, STATUS, GRANT };

struct TopicKind {
  const char* prefix; /* the topic, or the beginning of it (measurement/NODE, record/...) */
  enum Kind kind;
  const dds_topic_descriptor_t* desc;
  int durable; /* the run's writers are TRANSIENT_LOCAL: a late reader gets the last sample */
};

static const struct TopicKind kTopics[] = {
    {"scole/plant_state", PLANT, &scole_PlantState_desc, 0},
    {"scole/measurement", MEAS, &scole_Measurement_desc, 0},
    {"scole/command", CMD, &scole_Command_desc, 1},
    {"scole/shadow_command", CMD, &scole_Command_desc, 0},
    {"scole/maneuver_command", MAN, &scole_ManeuverCommand_desc, 0},
    {"scole/actuator_force", FORCE, &scole_ActuatorForce_desc, 0},
    {"scole/design_model", DESIGN, &scole_DesignModelSample_desc, 1},
    {"scole/record/", BATCH, &scole_RecordBatch_desc, 0},
    {"scole/status", STATUS, &scole_Status_desc, 1},
    {"scole/grant", GRANT, &scole_StepGrant_desc, 1},
};

static double now_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static dds_sequence_double doubles(uint32_t n) {
  dds_sequence_double s = {n, n, dds_sequence_double_allocbuf(n), true};
  for (uint32_t i = 0; i < n; ++i) s._buffer[i] = 1.0 + 1e-3 * (double)i;
  return s;
}
static dds_sequence_long longs(uint32_t n, int32_t v) {
  dds_sequence_long s = {n, n, dds_sequence_long_allocbuf(n), true};
  for (uint32_t i = 0; i < n; ++i) s._buffer[i] = v;
  return s;
}
static dds_sequence_string strings(uint32_t n, const char* stem) {
  dds_sequence_string s = {n, n, dds_sequence_string_allocbuf(n), true};
  for (uint32_t i = 0; i < n; ++i) {
    char b[64];
    snprintf(b, sizeof b, "%s%u", stem, i);
    s._buffer[i] = dds_string_dup(b);
  }
  return s;
}

/* A sample of `kind` made up, with long sequences: 1000 DOF and 40 modes for a plant state,
 * 300 sensor channels and 40 modes for the design model, 6000 values (48 KB) for a batch. */
static void* made_sample(enum Kind kind, char* run_id) {
  switch (kind) {
    case PLANT: {
      scole_PlantState* s = dds_alloc(sizeof *s);
      *s = (scole_PlantState){run_id,        0,           0.0,         doubles(1000), doubles(1000),
                              doubles(1000), doubles(40), doubles(40), 1.0,           1.0,
                              doubles(40)};
      return s;
    }
    case MEAS: {
      scole_Measurement* s = dds_alloc(sizeof *s);
      *s = (scole_Measurement){run_id, 0, doubles(300)};
      return s;
    }
    case CMD: {
      scole_Command* s = dds_alloc(sizeof *s);
      *s = (scole_Command){run_id, dds_string_dup("udc"), 0, doubles(64)};
      return s;
    }
    case MAN: {
      scole_ManeuverCommand* s = dds_alloc(sizeof *s);
      *s = (scole_ManeuverCommand){run_id, 0, doubles(64)};
      return s;
    }
    case FORCE: {
      scole_ActuatorForce* s = dds_alloc(sizeof *s);
      *s = (scole_ActuatorForce){run_id,      0,           0.01,        doubles(65), doubles(65),
                                 doubles(65), doubles(65), doubles(64), doubles(64), doubles(64)};
      return s;
    }
    case DESIGN: {
      scole_DesignModelSample* s = dds_alloc(sizeof *s);
      *s = (scole_DesignModelSample){run_id,
                                     strings(300, "sensor"),
                                     longs(300, 6),
                                     longs(300, 0),
                                     strings(64, "actuator"),
                                     longs(64, 6),
                                     40,
                                     doubles(40),
                                     doubles(300 * 40),
                                     doubles(300 * 40),
                                     doubles(64 * 40),
                                     doubles(64 * 40),
                                     doubles(64 * 64),
                                     doubles(300),
                                     doubles(64),
                                     10.0,
                                     10.0,
                                     0.01};
      return s;
    }
    case BATCH: {
      scole_RecordBatch* s = dds_alloc(sizeof *s);
      *s = (scole_RecordBatch){run_id, 0, 8, longs(8 * 6, 125), doubles(6000)};
      return s;
    }
    case STATUS: {
      scole_Status* s = dds_alloc(sizeof *s);
      *s = (scole_Status){
          run_id,
          dds_string_dup("plant"),
          0,
          2,
          dds_string_dup("running"),
          1,
          true,
          0,
          strings(8, "000000000000000000000000"),
          {0, 0, NULL, false},
          1,
          dds_string_dup("0000000000000000000000000000000000000000000000000000000000000000")};
      return s;
    }
    case GRANT: {
      scole_StepGrant* s = dds_alloc(sizeof *s);
      memset(s, 0, sizeof *s);
      s->run_id = run_id;
      s->step_max = -1;
      s->dt_ns = 10000000;
      return s;
    }
  }
  return NULL;
}

/* The key members of a sample that the instances differ by (KEYS > 1): the run id, or the
 * second key (controller, component) with the run's run id. */
static void set_key(enum Kind kind, void* s, char* run_id, char* variant, char* second) {
  switch (kind) {
    case CMD:
      ((scole_Command*)s)->run_id = run_id;
      ((scole_Command*)s)->controller = second;
      return;
    case STATUS:
      ((scole_Status*)s)->run_id = run_id;
      ((scole_Status*)s)->component = second;
      return;
    default:
      *(char**)s = variant; /* run_id is every type's first member */
  }
}

/* The step the sample carries (up to 128 steps past the one seen). */
static void set_step(enum Kind kind, void* s, int64_t step) {
  switch (kind) {
    case PLANT:
      ((scole_PlantState*)s)->step = step;
      return;
    case MEAS:
      ((scole_Measurement*)s)->step = step;
      return;
    case CMD:
      ((scole_Command*)s)->step = step;
      return;
    case MAN:
      ((scole_ManeuverCommand*)s)->step = step;
      return;
    case FORCE:
      ((scole_ActuatorForce*)s)->step = step;
      return;
    case BATCH:
      ((scole_RecordBatch*)s)->first_step = step;
      return;
    case STATUS:
      ((scole_Status*)s)->step = step;
      return;
    case DESIGN:
    case GRANT:
      return;
  }
}
static int64_t step_of(enum Kind kind, const void* s) {
  switch (kind) {
    case PLANT:
      return ((const scole_PlantState*)s)->step;
    case MEAS:
      return ((const scole_Measurement*)s)->step;
    case CMD:
      return ((const scole_Command*)s)->step;
    case MAN:
      return ((const scole_ManeuverCommand*)s)->step;
    case FORCE:
      return ((const scole_ActuatorForce*)s)->step;
    case BATCH:
      return ((const scole_RecordBatch*)s)->first_step;
    case STATUS:
      return ((const scole_Status*)s)->step;
    default:
      return 0;
  }
}

/* A sample of the run's on `topic` (taken into memory of our own), or NULL after `wait_s`. */
static void* seen_sample(dds_entity_t part, dds_entity_t topic, const struct TopicKind* t,
                         const char* run_id, double wait_s) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  if (t->durable) dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  const dds_entity_t r = dds_create_reader(part, topic, q, NULL);
  dds_delete_qos(q);
  if (r < 0) return NULL;
  void* s = dds_alloc(t->desc->m_size);
  const double end = now_s() + wait_s;
  while (now_s() < end) {
    void* buf[1] = {s};
    dds_sample_info_t info;
    if (dds_take(r, buf, &info, 1, 1) == 1 && info.valid_data && strcmp(*(char**)s, run_id) == 0) {
      dds_delete(r);
      return s;
    }
    dds_sleepfor(DDS_MSECS(5));
  }
  dds_delete(r);
  dds_free(s);
  return NULL;
}

int main(int argc, char** argv) {
  if (argc != 6 && argc != 7) {
    fprintf(stderr, "usage: %s DOMAIN RUN_ID TOPIC RATE SECONDS [KEYS]\n", argv[0]);
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  char* run_id = argv[2];
  const char* name = argv[3];
  const double rate = atof(argv[4]), seconds = atof(argv[5]);
  const int keys = argc == 7 ? atoi(argv[6]) : 1;
  const struct TopicKind* t = NULL;
  for (size_t i = 0; i < sizeof kTopics / sizeof kTopics[0]; ++i)
    if (strncmp(name, kTopics[i].prefix, strlen(kTopics[i].prefix)) == 0 &&
        (kTopics[i].kind == MEAS || kTopics[i].kind == BATCH ||
         strcmp(name, kTopics[i].prefix) == 0))
      t = &kTopics[i];
  if (t == NULL || rate <= 0 || seconds <= 0 || keys < 1) {
    fprintf(stderr, "%s: unknown topic %s, or a bad rate, time or key count\n", argv[0], name);
    return 2;
  }
  const dds_entity_t part = dds_create_participant(domain, NULL, NULL);
  if (part < 0) return 1;
  const dds_entity_t topic = dds_create_topic(part, t->desc, name, NULL, NULL);
  if (topic < 0) return 1;
  void* s = seen_sample(part, topic, t, run_id, 3.0);
  const int seen = s != NULL;
  if (!seen) s = made_sample(t->kind, run_id);
  const int64_t step0 = step_of(t->kind, s);
  /* Durable, as the run's durable writers: it matches the durable readers too (a volatile
   * writer does not); KEEP_LAST 1, so that writing never waits for a reader. */
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  const dds_entity_t w = dds_create_writer(part, topic, q, NULL);
  dds_delete_qos(q);
  if (w < 0) return 1;
  /* The key variants: "R~n" (or the second key "C~n"); variant 0 is the run's own. */
  char** variant = calloc((size_t)keys, sizeof *variant);
  char** second = calloc((size_t)keys, sizeof *second);
  const char* own2 = t->kind == CMD      ? ((scole_Command*)s)->controller
                     : t->kind == STATUS ? ((scole_Status*)s)->component
                                         : "";
  for (int k = 0; k < keys; ++k) {
    char b[512];
    snprintf(b, sizeof b, "%s~%d", run_id, k);
    variant[k] = k == 0 ? run_id : strdup(b);
    snprintf(b, sizeof b, "%s~%d", own2, k);
    second[k] = k == 0 ? strdup(own2) : strdup(b);
  }
  long long written = 0, failed = 0;
  const double t0 = now_s(), end = t0 + seconds;
  for (;;) {
    const double now = now_s();
    if (now >= end) break;
    /* Paced: sample i goes at t0 + i / rate, or as soon after as the writer lets it. */
    const double due = t0 + (double)written / rate;
    if (due > now) {
      dds_sleepfor((dds_duration_t)((due - now) * 1e9));
      continue;
    }
    const int k = (int)(written % keys);
    set_key(t->kind, s, run_id, variant[k], second[k]);
    set_step(t->kind, s, step0 + 1 + written % 128);
    if (dds_write(w, s) == DDS_RETCODE_OK)
      ++written;
    else
      ++failed;
  }
  const double took = now_s() - t0;
  printf(
      "{\"topic\": \"%s\", \"written\": %lld, \"failed\": %lld, \"seconds\": %.2f, "
      "\"rate\": %.0f, \"keys\": %d, \"template\": \"%s\"}\n",
      name, written, failed, took, (double)written / took, keys, seen ? "seen" : "made");
  fflush(stdout);
  dds_delete(part);
  return 0;
}
