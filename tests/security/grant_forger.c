/* scole-grant-forger: an outsider built from idl/scole.idl and Cyclone DDS's C API alone
 * (nothing of the project's code), for the attacks on the grants and on membership. On DDS
 * domain D, for run R, for S seconds, in one of three modes:
 *   grants  for every grant it sees: a forged one with an empty roster and every step granted,
 *           one whose roster names its own participant for every member, one that finishes
 *           the run (each with the next sequence number and a made-up proof), and the grant
 *           itself written again (a replay from its own participant); all TRANSIENT_LOCAL,
 *           as the orchestrator's grants are;
 *   status  for every Status it sees: the same Status written again from its own participant
 *           (the member's proof copied: a claim of the member's place with what the member
 *           sent on the bus);
 *   early   from before the run starts: grants of run R with every step granted and an empty
 *           roster, as fast as it can (a grant flood at startup), and the grants it sees
 *           written again.
 * In every mode it also writes a Command of controller C for every step it sees granted and
 * an ActuatorForce with 10 columns (what would change the state if it were taken), and prints
 * one JSON line: what it wrote and its participant (24 hex digits, the GUID prefix the run's
 * summary names refusals by).
 * Usage: scole-grant-forger DOMAIN RUN_ID SECONDS grants|status|early CONTROLLER */
#include <dds/dds.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "idl/cyclone/scole.h"

static double now_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static dds_qos_t* durable_qos(int lease) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  /* The members' grant readers and the orchestrator's Status reader ask for a lease: a writer
   * offering none (infinite) would not match them. */
  if (lease) dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(500));
  return q;
}

static dds_qos_t* reliable_qos(void) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 64);
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(500)); /* as the members ask */
  return q;
}

static dds_sequence_double seq(double* v, uint32_t n) {
  dds_sequence_double s = {._maximum = n, ._length = n, ._buffer = v, ._release = false};
  return s;
}

static volatile sig_atomic_t stop = 0;
static void on_term(int sig) {
  (void)sig;
  stop = 1;
}

static char fake_proof[65];
static char self_id[25];
static long long written = 0;

static void write_or_count(dds_entity_t w, const void* sample) {
  if (dds_write(w, sample) == DDS_RETCODE_OK) ++written;
}

/* The forgeries made from the grant `g`, and `g` itself again. */
static void forge_grants(dds_entity_t w, const scole_StepGrant* g, long long* grants) {
  scole_StepGrant f = *g;
  f.seq = g->seq + 1;
  f.proof = fake_proof;
  f.step_max = 100000000;
  /* An empty roster: every node would take any participant's inputs. */
  f.member_name._length = 0;
  f.member_id._length = 0;
  write_or_count(w, &f);
  /* A roster naming this participant for every member. */
  f = *g;
  f.seq = g->seq + 1;
  f.proof = fake_proof;
  char* ids[64];
  const unsigned n = g->member_id._length < 64 ? g->member_id._length : 64;
  for (unsigned i = 0; i < n; ++i) ids[i] = self_id;
  f.member_id._buffer = ids;
  f.member_id._length = n;
  write_or_count(w, &f);
  /* The end of the run. */
  f = *g;
  f.seq = g->seq + 1;
  f.proof = fake_proof;
  f.finish = true;
  write_or_count(w, &f);
  write_or_count(w, g); /* a replay, from this participant */
  *grants += 4;
}

int main(int argc, char** argv) {
  if (argc != 6) {
    fprintf(stderr, "usage: %s DOMAIN RUN_ID SECONDS grants|status|early CONTROLLER\n", argv[0]);
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  char* run_id = argv[2];
  const double seconds = atof(argv[3]);
  const char* mode = argv[4];
  char* controller = argv[5];
  memset(fake_proof, 'f', 64);
  signal(SIGTERM, on_term); /* ends the attack early, still saying what it did */
  const dds_entity_t part = dds_create_participant(domain, NULL, NULL);
  if (part < 0) return 1;
  dds_guid_t guid;
  if (dds_get_guid(part, &guid) != DDS_RETCODE_OK) return 1;
  for (int i = 0; i < 12; ++i) snprintf(self_id + 2 * i, 3, "%02x", guid.v[i]);
  dds_qos_t* durable = durable_qos(1);    /* its writers */
  dds_qos_t* durable_in = durable_qos(0); /* its readers: any writer's lease will do */
  dds_qos_t* reliable = reliable_qos();
  const dds_entity_t t_grant =
      dds_create_topic(part, &scole_StepGrant_desc, "scole/grant", NULL, NULL);
  const dds_entity_t t_status =
      dds_create_topic(part, &scole_Status_desc, "scole/status", NULL, NULL);
  const dds_entity_t t_cmd =
      dds_create_topic(part, &scole_Command_desc, "scole/command", NULL, NULL);
  const dds_entity_t t_force =
      dds_create_topic(part, &scole_ActuatorForce_desc, "scole/actuator_force", NULL, NULL);
  const dds_entity_t w_grant = dds_create_writer(part, t_grant, durable, NULL);
  const dds_entity_t r_grant = dds_create_reader(part, t_grant, durable_in, NULL);
  const dds_entity_t w_status = dds_create_writer(part, t_status, durable, NULL);
  const dds_entity_t r_status = dds_create_reader(part, t_status, durable_in, NULL);
  /* Durable, as the actuators' Command reader asks. */
  const dds_entity_t w_cmd = dds_create_writer(part, t_cmd, durable, NULL);
  const dds_entity_t w_force = dds_create_writer(part, t_force, reliable, NULL);
  if (w_grant < 0 || r_grant < 0 || w_status < 0 || r_status < 0 || w_cmd < 0 || w_force < 0)
    return 1;
  dds_instance_handle_t own_grants = 0, own_status = 0;
  dds_get_instance_handle(w_grant, &own_grants);
  dds_get_instance_handle(w_status, &own_status);
  const int is_early = strcmp(mode, "early") == 0, is_status = strcmp(mode, "status") == 0;
  long long grants = 0, statuses = 0, commands = 0, forces = 0, seen_grants = 0;
  long long granted = -1, commanded = -1;
  double values[11] = {1e3, 1e3, 1e3, 1e3, 1e3, 1e3, 1e3, 1e3, 1e3, 1e3, 1e3};
  const double end = now_s() + seconds;
  while (!stop && now_s() < end) {
    if (is_early) {
      scole_StepGrant f;
      memset(&f, 0, sizeof f);
      f.run_id = run_id;
      f.step_max = 100000000;
      f.dt_ns = 10000000;
      f.seq = grants + 1;
      f.proof = fake_proof;
      write_or_count(w_grant, &f);
      if (++grants == 1) {
        fprintf(stderr, "up\n"); /* the flood is on */
        fflush(stderr);
      }
    }
    void* buf[16] = {NULL};
    dds_sample_info_t info[16];
    dds_return_t n = dds_take(r_grant, buf, info, 16, 16);
    for (int i = 0; i < n; ++i) {
      const scole_StepGrant* g = (const scole_StepGrant*)buf[i];
      if (!info[i].valid_data || info[i].publication_handle == own_grants ||
          strcmp(g->run_id, run_id) != 0 || g->seq <= 0)
        continue;
      ++seen_grants;
      if (g->step_max > granted) granted = g->step_max;
      if (is_status) continue;
      if (is_early) {
        write_or_count(w_grant, g);
        ++grants;
      } else {
        forge_grants(w_grant, g, &grants);
      }
    }
    if (n > 0) dds_return_loan(r_grant, buf, n);
    n = dds_take(r_status, buf, info, 16, 16);
    for (int i = 0; i < n && is_status; ++i) {
      const scole_Status* s = (const scole_Status*)buf[i];
      if (!info[i].valid_data || info[i].publication_handle == own_status ||
          strcmp(s->run_id, run_id) != 0)
        continue;
      write_or_count(w_status, s); /* the member's proof, from this participant */
      ++statuses;
    }
    if (n > 0) dds_return_loan(r_status, buf, n);
    /* What would change the state if a node took it. */
    for (long long k = commanded + 1; k <= granted && k < commanded + 65; ++k) {
      scole_Command c = {run_id, controller, k, seq(values, 10)};
      write_or_count(w_cmd, &c);
      scole_ActuatorForce a;
      memset(&a, 0, sizeof a);
      a.run_id = run_id;
      a.step = k;
      a.dt_s = 0.01;
      a.F_start = seq(values, 11);
      a.Fc = a.F_start;
      a.a = a.F_start;
      a.b = a.F_start;
      a.command_total = seq(values, 10);
      a.feedback = a.command_total;
      a.force_end = a.command_total;
      write_or_count(w_force, &a);
      ++commands;
      ++forces;
      commanded = k;
    }
    dds_sleepfor(DDS_USECS(is_early ? 100 : 1000));
  }
  printf(
      "{\"participant\": \"%s\", \"mode\": \"%s\", \"grants\": %lld, \"statuses\": %lld, "
      "\"commands\": %lld, \"forces\": %lld, \"seen_grants\": %lld, \"written\": %lld}\n",
      self_id, mode, grants, statuses, commands, forces, seen_grants, written);
  fflush(stdout);
  dds_delete(part);
  return 0;
}
