/* scole-swap-forger: an outsider built from idl/scole.idl and Cyclone DDS's C API alone
 * (nothing of the project's code), for the swap attacks. On DDS domain D, for run R, it
 *   - writes SwapRequest samples asking for controller T, as fast as the reader takes them
 *     (every other one with a made-up proof of 64 hex digits, the others with none), and
 *   - answers every SwapRequest it sees with a forged SwapReply "refused", the request's id,
 *     with a made-up proof (TRANSIENT_LOCAL, as the orchestrator's replies are),
 * for S seconds, then prints what it wrote as one JSON line.
 * Usage: scole-swap-forger DOMAIN RUN_ID TO SECONDS */
#include <dds/dds.h>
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

int main(int argc, char** argv) {
  if (argc != 5) {
    fprintf(stderr, "usage: %s DOMAIN RUN_ID TO SECONDS\n", argv[0]);
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  char* run_id = argv[2];
  char* to = argv[3];
  const double seconds = atof(argv[4]);
  const dds_entity_t part = dds_create_participant(domain, NULL, NULL);
  if (part < 0) return 1;
  const dds_entity_t t_req =
      dds_create_topic(part, &scole_SwapRequest_desc, "scole/swap_request", NULL, NULL);
  const dds_entity_t t_rep =
      dds_create_topic(part, &scole_SwapReply_desc, "scole/swap_reply", NULL, NULL);
  dds_qos_t* rel = dds_create_qos();
  dds_qset_reliability(rel, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(rel, DDS_HISTORY_KEEP_LAST, 100);
  dds_qos_t* durable = dds_create_qos();
  dds_qset_reliability(durable, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(durable, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(durable, DDS_HISTORY_KEEP_LAST, 100);
  const dds_entity_t w_req = dds_create_writer(part, t_req, rel, NULL);
  const dds_entity_t r_req = dds_create_reader(part, t_req, rel, NULL);
  const dds_entity_t w_rep = dds_create_writer(part, t_rep, durable, NULL);
  if (w_req < 0 || r_req < 0 || w_rep < 0) return 1;
  char fake[65];
  memset(fake, 'a', 64);
  fake[64] = '\0';
  char id[64];
  long long requests = 0, replies = 0;
  const double end = now_s() + seconds;
  while (now_s() < end) {
    snprintf(id, sizeof id, "forged-%lld", requests);
    scole_SwapRequest q = {run_id, id, to, -1, (requests % 2) ? fake : ""};
    if (dds_write(w_req, &q) == DDS_RETCODE_OK) ++requests;
    void* buf[16] = {NULL};
    dds_sample_info_t info[16];
    const dds_return_t n = dds_take(r_req, buf, info, 16, 16);
    for (int i = 0; i < n; ++i) {
      const scole_SwapRequest* seen = (const scole_SwapRequest*)buf[i];
      if (!info[i].valid_data || strncmp(seen->request_id, "forged-", 7) == 0) continue;
      scole_SwapReply r = {seen->run_id, seen->request_id,      0,   -1, "",
                           seen->to,     "refused by a forger", fake};
      if (dds_write(w_rep, &r) == DDS_RETCODE_OK) ++replies;
    }
    if (n > 0) dds_return_loan(r_req, buf, n);
    dds_sleepfor(DDS_USECS(500));
  }
  printf("{\"requests\": %lld, \"replies\": %lld}\n", requests, replies);
  fflush(stdout);
  dds_delete(part);
  return 0;
}
