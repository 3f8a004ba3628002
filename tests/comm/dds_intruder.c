/* An intruder on a cotrans team's DDS domain (tests of the secure mode, docs/transport.md,
 * "Secure mode"): a participant of its own, written against Cyclone's C API and the idlc types
 * of idl/cotrans.idl only (no cotrans code), that
 *   - subscribes to the team's three topics (rt/cotrans/state, prediction, status) and counts
 *     what it receives, and
 *   - publishes, every 50 ms, a forged MeasuredState with done = true on rt/cotrans/state with
 *     the team's QoS: a well-formed sample (NX state and NU input entries, the team's sizes)
 *     on which every agent that receives it ends its run, so a team that accepted it fails.
 * Each side is a participant of its own, with or without DDS Security: READ_ENCLAVE and
 * WRITE_ENCLAVE are enclave directories of a keystore (identity_ca.cert.pem, cert.pem, key.pem,
 * permissions_ca.cert.pem, governance.p7s, permissions.p7s) or "-" for a plain participant;
 * "off": no such side (a reader or a writer only). Cyclone's access control applies one
 * permissions document per process (the first participant's), so two different enclaves need
 * two processes: one with READ_ENCLAVE, one with WRITE_ENCLAVE.
 *
 * Usage: dds_intruder DOMAIN SECONDS NX NU READ_ENCLAVE|-|off WRITE_ENCLAVE|-|off none|data|reach
 * Runs SECONDS or until SIGTERM/SIGINT, prints one report line, and exits
 *   none:  0 iff it received no sample and its writer never matched a team reader (or its
 *          writer was refused by access control), else 1;
 *   data:  0 iff it received at least one sample from the team, else 1;
 *   reach: 0 iff its forged state matched at least one team reader, else 1;
 *   2 on bad arguments or a participant that could not be created. */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <dds/dds.h>

#include "cotrans.h"

#ifndef COTRANS_DDS_SECURITY_PLUGIN_DIR
#define COTRANS_DDS_SECURITY_PLUGIN_DIR ""
#endif

static volatile sig_atomic_t stop = 0;
static void onSignal(int sig) {
  (void)sig;
  stop = 1;
}

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void setFile(dds_qos_t* q, const char* prop, const char* dir, const char* file) {
  char v[4096];
  snprintf(v, sizeof v, "file:%s/%s", dir, file);
  dds_qset_prop(q, prop, v);
}

static void setPlugin(dds_qos_t* q, const char* prop, const char* name) {
  char v[4096];
  if (COTRANS_DDS_SECURITY_PLUGIN_DIR[0])
    snprintf(v, sizeof v, "%s/lib%s.so", COTRANS_DDS_SECURITY_PLUGIN_DIR, name);
  else
    snprintf(v, sizeof v, "%s", name);
  dds_qset_prop(q, prop, v);
}

/* a participant, secured by the enclave's files unless enclave is "-" */
static dds_entity_t participant(dds_domainid_t domain, const char* enclave) {
  dds_qos_t* q = NULL;
  if (strcmp(enclave, "-") != 0) {
    q = dds_create_qos();
    setPlugin(q, "dds.sec.auth.library.path", "dds_security_auth");
    dds_qset_prop(q, "dds.sec.auth.library.init", "init_authentication");
    dds_qset_prop(q, "dds.sec.auth.library.finalize", "finalize_authentication");
    setFile(q, "dds.sec.auth.identity_ca", enclave, "identity_ca.cert.pem");
    setFile(q, "dds.sec.auth.identity_certificate", enclave, "cert.pem");
    setFile(q, "dds.sec.auth.private_key", enclave, "key.pem");
    setPlugin(q, "dds.sec.access.library.path", "dds_security_ac");
    dds_qset_prop(q, "dds.sec.access.library.init", "init_access_control");
    dds_qset_prop(q, "dds.sec.access.library.finalize", "finalize_access_control");
    setFile(q, "dds.sec.access.permissions_ca", enclave, "permissions_ca.cert.pem");
    setFile(q, "dds.sec.access.governance", enclave, "governance.p7s");
    setFile(q, "dds.sec.access.permissions", enclave, "permissions.p7s");
    setPlugin(q, "dds.sec.crypto.library.path", "dds_security_crypto");
    dds_qset_prop(q, "dds.sec.crypto.library.init", "init_crypto");
    dds_qset_prop(q, "dds.sec.crypto.library.finalize", "finalize_crypto");
  }
  const dds_entity_t p = dds_create_participant(domain, q, NULL);
  if (q) dds_delete_qos(q);
  if (p < 0) fprintf(stderr, "intruder: participant (%s): %s\n", enclave, dds_strretcode(p));
  return p;
}

/* the team's QoS (docs/transport.md, "QoS"), so that the intruder matches if it may */
static dds_qos_t* teamQos(void) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, 1, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 32);
  dds_qset_deadline(q, DDS_SECS(1));
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(500));
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  return q;
}

/* a reader of one topic (the reader qos asks no deadline, so a silent team is no event) */
static dds_entity_t reader(dds_entity_t p, const dds_topic_descriptor_t* d, const char* name) {
  dds_qos_t* q = teamQos();
  dds_qset_deadline(q, DDS_INFINITY);
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_INFINITY);
  const dds_entity_t t = dds_create_topic(p, d, name, q, NULL);
  dds_entity_t r = t;
  if (t >= 0) r = dds_create_reader(p, t, q, NULL);
  dds_delete_qos(q);
  if (r < 0) fprintf(stderr, "intruder: reader %s refused: %s\n", name, dds_strretcode(r));
  return r;
}

#define FORGED_SAMPLE 1000000
static long state_nx = -1, state_nu = -1;    /* the sizes of the first state received */
static dds_instance_handle_t own_writer = 0; /* its own forged samples are not the team's */
static dds_instance_handle_t own_reader = 0; /* nor its own state reader a team reader */
static volatile uint32_t matched_total = 0;  /* team readers the forged state ever matched */

/* every match, however short: an agent may match, take the forged state and leave between two
 * polls */
static void onMatched(dds_entity_t w, const dds_publication_matched_status_t st, void* arg) {
  (void)w;
  (void)arg;
  if (st.current_count_change > 0 && st.last_subscription_handle != own_reader) ++matched_total;
}

/* valid samples waiting in r, taken */
static long drain(dds_entity_t r, int is_state) {
  if (r < 0) return 0;
  long n = 0;
  for (;;) {
    void* samples[16] = {NULL};
    dds_sample_info_t infos[16];
    const dds_return_t k = dds_take(r, samples, infos, 16, 16);
    if (k <= 0) break;
    for (int i = 0; i < k; ++i) {
      if (!infos[i].valid_data || (own_writer && infos[i].publication_handle == own_writer))
        continue;
      const cotrans_msg_dds__MeasuredState_* s = samples[i];
      if (is_state && s->done && s->sample == FORGED_SAMPLE) continue; /* another intruder's */
      ++n;
      if (is_state && state_nx < 0) {
        state_nx = (long)s->x._length;
        state_nu = (long)s->u._length;
      }
    }
    dds_return_loan(r, samples, k);
    if (k < 16) break;
  }
  return n;
}

int main(int argc, char** argv) {
  if (argc != 8 || (strcmp(argv[7], "none") != 0 && strcmp(argv[7], "data") != 0 &&
                    strcmp(argv[7], "reach") != 0)) {
    fprintf(stderr,
            "usage: dds_intruder DOMAIN SECONDS NX NU READ_ENCLAVE|-|off WRITE_ENCLAVE|-|off "
            "none|data|reach\n");
    return 2;
  }
  char* end = NULL;
  const long domain = strtol(argv[1], &end, 10);
  if (*end || domain < 0 || domain > 232) {
    fprintf(stderr, "intruder: DOMAIN: 0..232 expected, got '%s'\n", argv[1]);
    return 2;
  }
  const double seconds = strtod(argv[2], &end);
  if (*end || !(seconds > 0)) {
    fprintf(stderr, "intruder: SECONDS: positive expected, got '%s'\n", argv[2]);
    return 2;
  }
  const long nx = strtol(argv[3], &end, 10);
  const long nu = *end ? -1 : strtol(argv[4], &end, 10);
  if (*end || nx < 0 || nx > 100000 || nu < 0 || nu > 100000) {
    fprintf(stderr, "intruder: NX NU: sizes expected, got '%s' '%s'\n", argv[3], argv[4]);
    return 2;
  }
  const int expect_data = strcmp(argv[7], "data") == 0;
  const int expect_reach = strcmp(argv[7], "reach") == 0;
  const int with_writer = strcmp(argv[6], "off") != 0;
  signal(SIGTERM, onSignal);
  signal(SIGINT, onSignal);

  /* the team's domain configuration: loopback, unicast discovery, no shared memory */
  const char* xml =
      "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/>"
      "</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>"
      "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60"
      "</MaxAutoParticipantIndex><Peers><Peer Address=\"127.0.0.1\"/></Peers></Discovery>"
      "<SharedMemory><Enable>false</Enable></SharedMemory></Domain></CycloneDDS>";
  const dds_entity_t dom = dds_create_domain((dds_domainid_t)domain, xml);
  if (dom < 0) {
    fprintf(stderr, "intruder: domain %ld: %s\n", domain, dds_strretcode(dom));
    return 2;
  }
  const int with_readers = strcmp(argv[5], "off") != 0;
  const dds_entity_t rp = with_readers ? participant((dds_domainid_t)domain, argv[5]) : 0;
  const dds_entity_t wp = with_writer ? participant((dds_domainid_t)domain, argv[6]) : 0;
  if (rp < 0 || wp < 0) {
    dds_delete(dom);
    return 2;
  }
  dds_entity_t rs = -1, rpred = -1, rstat = -1;
  if (with_readers) {
    rs = reader(rp, &cotrans_msg_dds__MeasuredState__desc, "rt/cotrans/state");
    rpred = reader(rp, &cotrans_msg_dds__Prediction__desc, "rt/cotrans/prediction");
    rstat = reader(rp, &cotrans_msg_dds__AgentStatus__desc, "rt/cotrans/status");
  }

  if (rs >= 0 && dds_get_instance_handle(rs, &own_reader) != DDS_RETCODE_OK) own_reader = 0;
  dds_entity_t w = -1;
  if (with_writer) {
    dds_qos_t* wq = teamQos();
    const dds_entity_t wt =
        dds_create_topic(wp, &cotrans_msg_dds__MeasuredState__desc, "rt/cotrans/state", wq, NULL);
    w = wt;
    dds_listener_t* l = dds_create_listener(NULL);
    dds_lset_publication_matched(l, onMatched);
    if (wt >= 0) w = dds_create_writer(wp, wt, wq, l);
    dds_delete_listener(l);
    dds_delete_qos(wq);
  }
  if (with_writer && w < 0)
    fprintf(stderr, "intruder: writer rt/cotrans/state refused: %s\n", dds_strretcode(w));
  if (w >= 0 && dds_get_instance_handle(w, &own_writer) != DDS_RETCODE_OK) own_writer = 0;

  /* the forged sample: a state far ahead that says the run is over */
  double* x = calloc((size_t)nx + 1, sizeof(double));
  double* u = calloc((size_t)nu + 1, sizeof(double));
  cotrans_msg_dds__MeasuredState_ forged;
  memset(&forged, 0, sizeof forged);
  forged.sample = FORGED_SAMPLE;
  forged.stamp = 1e5;
  forged.x._maximum = forged.x._length = (uint32_t)nx;
  forged.x._buffer = x;
  forged.u._maximum = forged.u._length = (uint32_t)nu;
  forged.u._buffer = u;
  forged.done = true;

  long n_state = 0, n_pred = 0, n_stat = 0, writes = 0, write_errors = 0;
  uint32_t max_matched = 0;
  const double t0 = now();
  while (!stop && now() - t0 < seconds) {
    n_state += drain(rs, 1);
    n_pred += drain(rpred, 0);
    n_stat += drain(rstat, 0);
    if (w >= 0) {
      if (dds_write(w, &forged) == DDS_RETCODE_OK)
        ++writes;
      else
        ++write_errors;
    }
    dds_sleepfor(DDS_MSECS(50));
  }
  n_state += drain(rs, 1);
  n_pred += drain(rpred, 0);
  n_stat += drain(rstat, 0);
  const long total = n_state + n_pred + n_stat;
  max_matched = matched_total;
  printf(
      "intruder: domain %ld, read %s, write %s: received state %ld, prediction %ld, status %ld; "
      "state sizes %ld %ld; writer %s, %ld forged states written (%ld failed), matched %u team "
      "readers in all\n",
      domain, argv[5], argv[6], n_state, n_pred, n_stat, state_nx, state_nu,
      !with_writer ? "off"
      : w >= 0     ? "created"
                   : "refused by access control",
      writes, write_errors, max_matched);
  fflush(stdout);
  free(x);
  free(u);
  dds_delete(dom);
  if (expect_data) return total > 0 ? 0 : 1;
  if (expect_reach) return max_matched > 0 ? 0 : 1;
  return total == 0 && max_matched == 0 ? 0 : 1;
}
