/* A stand-in for a stock ROS 2 node (rmw_cyclonedds_cpp on its default settings apart from
 * CYCLONEDDS_URI) on a cotrans team's domain (docs/transport.md, "ROS 2 out of the box"). It is
 * independent of cotrans: plain C against Cyclone's C API and the types idlc generates from the
 * IDL that tests/ros2/msg_to_idl.py writes from the .msg files of ros2/cotrans by ROS 2's rules
 * (not from idl/cotrans.idl). Its participant is created with Cyclone's defaults, so the only
 * configuration is CYCLONEDDS_URI, and every reader and writer has ROS 2's default QoS
 * (rmw_qos_profile_default: RELIABLE, VOLATILE, KEEP_LAST 10, no deadline, automatic liveliness
 * with an infinite lease; data representation left at Cyclone's default as rmw_cyclonedds does),
 * except the hello reader's durability, TRANSIENT_LOCAL: each process announces itself once at
 * start-up, before a VOLATILE reader can have matched (as `ros2 topic echo --qos-durability
 * transient_local /cotrans/hello` reads it).
 *
 * It subscribes to every team topic (rt/cotrans/state, prediction, status, hello), counts and
 * decodes what it receives against the team's sizes, and, in mode `goals`, publishes on
 * rt/cotrans/goal once the team runs: three bad goals (goal 1 of m - 1 values, goal 2 with a NaN
 * written as XCDR2, goal 3 the given in-obstacle pose) and then goal 4, the given good pose.
 *
 * Usage: ros2_node DOMAIN SECONDS MODE NX M NQ NODES [GOOD_1..GOOD_M OBSTACLE_1..OBSTACLE_M]
 *   NX the team state's size, M the task dimension, NQ joints per agent, NODES horizon + 1
 *   echo:    exit 0 iff each of the four topics delivered a sample and all decoded to the sizes
 *   nothing: exit 0 iff no sample arrived and no writer matched within SECONDS ("saw nothing")
 *   goals:   as echo, and the last state before the end carries goal 4 (goal_id, x_des)
 * It ends at the plant's final state (done) or after SECONDS; 2 on bad arguments.
 *
 * SROS2's environment turns on DDS Security as rmw_cyclonedds does: ROS_SECURITY_ENABLE=true,
 * ROS_SECURITY_KEYSTORE=KS and ROS_SECURITY_ENCLAVE_OVERRIDE=/cotrans/monitor give the
 * participant the dds.sec.* properties of the enclave KS/enclaves/cotrans/monitor. */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <dds/dds.h>

#include "cotrans_ros2.h"

#ifndef COTRANS_DDS_SECURITY_PLUGIN_DIR
#define COTRANS_DDS_SECURITY_PLUGIN_DIR ""
#endif

enum { kState, kPrediction, kStatus, kHello, kTopics };
static const char* const kNames[kTopics] = {"rt/cotrans/state", "rt/cotrans/prediction",
                                            "rt/cotrans/status", "rt/cotrans/hello"};
static const dds_topic_descriptor_t* const kTypes[kTopics] = {
    &cotrans_msg_dds__MeasuredState__desc, &cotrans_msg_dds__Prediction__desc,
    &cotrans_msg_dds__AgentStatus__desc, &cotrans_msg_dds__Hello__desc};

struct Expect {
  unsigned nx, m, nq, nodes;
};

struct Seen {
  long count[kTopics];
  long bad[kTopics]; /* samples whose sizes do not fit the team */
  int done;          /* the plant's final state arrived */
  long long goal_id; /* of the last state before it */
  double x_des[8];
  unsigned x_des_len;
};

static volatile sig_atomic_t stop_requested = 0;
static void onSignal(int sig) {
  (void)sig;
  stop_requested = 1;
}

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ROS 2's default QoS (rmw_qos_profile_default) */
static dds_qos_t* ros2Qos(void) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
  dds_qset_liveliness(q, DDS_LIVELINESS_AUTOMATIC, DDS_INFINITY);
  return q;
}

static void setSecurityFile(dds_qos_t* q, const char* prop, const char* dir, const char* file) {
  char v[4096];
  snprintf(v, sizeof v, "file:%s/%s", dir, file);
  dds_qset_prop(q, prop, v);
}

/* plugin `what` (auth, access, crypto): library `lib`, entry points init_/finalize_`fn` */
static void setSecurityPlugin(dds_qos_t* q, const char* what, const char* lib, const char* fn) {
  char prop[128], v[4096];
  snprintf(prop, sizeof prop, "dds.sec.%s.library.path", what);
  if (COTRANS_DDS_SECURITY_PLUGIN_DIR[0])
    snprintf(v, sizeof v, "%s/lib%s.so", COTRANS_DDS_SECURITY_PLUGIN_DIR, lib);
  else
    snprintf(v, sizeof v, "%s", lib);
  dds_qset_prop(q, prop, v);
  snprintf(prop, sizeof prop, "dds.sec.%s.library.init", what);
  snprintf(v, sizeof v, "init_%s", fn);
  dds_qset_prop(q, prop, v);
  snprintf(prop, sizeof prop, "dds.sec.%s.library.finalize", what);
  snprintf(v, sizeof v, "finalize_%s", fn);
  dds_qset_prop(q, prop, v);
}

/* SROS2's environment as rmw_cyclonedds reads it: NULL (a plain participant) unless
 * ROS_SECURITY_ENABLE=true */
static dds_qos_t* sros2Qos(void) {
  const char* on = getenv("ROS_SECURITY_ENABLE");
  const char* ks = getenv("ROS_SECURITY_KEYSTORE");
  const char* enclave = getenv("ROS_SECURITY_ENCLAVE_OVERRIDE");
  if (on == NULL || strcmp(on, "true") != 0 || ks == NULL || enclave == NULL) return NULL;
  char dir[4096];
  snprintf(dir, sizeof dir, "%s/enclaves%s", ks, enclave);
  dds_qos_t* q = dds_create_qos();
  setSecurityFile(q, "dds.sec.auth.identity_ca", dir, "identity_ca.cert.pem");
  setSecurityFile(q, "dds.sec.auth.identity_certificate", dir, "cert.pem");
  setSecurityFile(q, "dds.sec.auth.private_key", dir, "key.pem");
  setSecurityFile(q, "dds.sec.access.permissions_ca", dir, "permissions_ca.cert.pem");
  setSecurityFile(q, "dds.sec.access.governance", dir, "governance.p7s");
  setSecurityFile(q, "dds.sec.access.permissions", dir, "permissions.p7s");
  setSecurityPlugin(q, "auth", "dds_security_auth", "authentication");
  setSecurityPlugin(q, "access", "dds_security_ac", "access_control");
  setSecurityPlugin(q, "crypto", "dds_security_crypto", "crypto");
  printf("ros2_node: DDS Security, enclave %s\n", dir);
  return q;
}

static void checkState(const cotrans_msg_dds__MeasuredState_* s, const struct Expect* e,
                       struct Seen* seen) {
  if (s->done) {
    seen->done = 1;
    return;
  }
  if (s->x._length != e->nx || s->u._length % e->m != 0 || s->x_des._length != e->m) {
    ++seen->bad[kState];
    return;
  }
  seen->goal_id = s->goal_id;
  seen->x_des_len = s->x_des._length < 8 ? s->x_des._length : 8;
  memcpy(seen->x_des, s->x_des._buffer, seen->x_des_len * sizeof(double));
}

static void checkSample(int topic, const void* sample, const struct Expect* e, struct Seen* seen) {
  ++seen->count[topic];
  if (topic == kState) {
    checkState(sample, e, seen);
  } else if (topic == kPrediction) {
    const cotrans_msg_dds__Prediction_* p = sample;
    if (p->nq != e->nq || p->q_hat._length != e->nq * e->nodes ||
        p->qd_hat._length != e->nq * e->nodes ||
        (p->x_o1._length != 0 && p->x_o1._length != e->m * e->nodes))
      ++seen->bad[topic];
  } else if (topic == kStatus) {
    const cotrans_msg_dds__AgentStatus_* a = sample;
    if (a->u._length != e->m || a->solver_status == NULL) ++seen->bad[topic];
  } else {
    const cotrans_msg_dds__Hello_* h = sample;
    if (h->scenario == NULL || h->scenario[0] == '\0') ++seen->bad[topic];
  }
}

static void takeAll(dds_entity_t reader, int topic, const struct Expect* e, struct Seen* seen) {
  void* samples[16] = {NULL};
  dds_sample_info_t infos[16];
  for (;;) {
    const dds_return_t n = dds_take(reader, samples, infos, 16, 16);
    if (n <= 0) return;
    for (int k = 0; k < n; ++k)
      if (infos[k].valid_data) checkSample(topic, samples[k], e, seen);
    dds_return_loan(reader, samples, n);
    if (n < 16) return;
  }
}

/* a writer of rt/cotrans/goal with ROS 2's default QoS; xcdr2: its data representation XCDR2 */
static dds_entity_t goalWriter(dds_entity_t pp, dds_entity_t topic, int xcdr2) {
  dds_qos_t* q = ros2Qos();
  if (xcdr2) {
    const dds_data_representation_id_t r = DDS_DATA_REPRESENTATION_XCDR2;
    dds_qset_data_representation(q, 1, &r);
  }
  const dds_entity_t w = dds_create_writer(pp, topic, q, NULL);
  dds_delete_qos(q);
  return w;
}

static int matched(dds_entity_t writer) {
  dds_publication_matched_status_t st;
  if (dds_get_publication_matched_status(writer, &st) < 0) return 0;
  return st.current_count > 0;
}

static void publishGoal(dds_entity_t writer, long long id, double* x, unsigned n) {
  cotrans_msg_dds__Goal_ g;
  memset(&g, 0, sizeof g);
  g.id = id;
  g.x_des._buffer = x;
  g.x_des._length = g.x_des._maximum = n;
  g.x_des._release = false;
  const dds_return_t rc = dds_write(writer, &g);
  printf("ros2_node: published goal %lld (%u values)%s\n", id, n, rc < 0 ? ": write failed" : "");
  dds_sleepfor(DDS_MSECS(20));
}

/* the three bad goals, then the good one (mode goals) */
static void publishGoals(dds_entity_t w1, dds_entity_t w2, unsigned m, const double* good,
                         const double* obstacle) {
  double x[8];
  memcpy(x, good, m * sizeof(double));
  publishGoal(w1, 1, x, m - 1); /* size */
  x[0] = NAN;
  publishGoal(w2, 2, x, m); /* non_finite, as XCDR2 */
  memcpy(x, obstacle, m * sizeof(double));
  publishGoal(w1, 3, x, m); /* obstacle */
  memcpy(x, good, m * sizeof(double));
  publishGoal(w1, 4, x, m); /* the good one */
}

static int anyMatched(const dds_entity_t* readers) {
  for (int t = 0; t < kTopics; ++t) {
    dds_subscription_matched_status_t st;
    if (dds_get_subscription_matched_status(readers[t], &st) == 0 && st.total_count > 0) return 1;
  }
  return 0;
}

static int report(const char* mode, const struct Seen* seen, const dds_entity_t* readers,
                  unsigned m, const double* good) {
  int ok = 1;
  long total = 0;
  for (int t = 0; t < kTopics; ++t) {
    printf("ros2_node: %s: %ld samples, %ld of the wrong sizes\n", kNames[t], seen->count[t],
           seen->bad[t]);
    total += seen->count[t];
    if (seen->count[t] == 0 || seen->bad[t] > 0) ok = 0;
  }
  if (strcmp(mode, "nothing") == 0) {
    const int none = total == 0 && !anyMatched(readers);
    printf("ros2_node: %s\n", none ? "saw nothing" : "saw the team");
    return none ? 0 : 1;
  }
  if (strcmp(mode, "goals") == 0) {
    int at_goal = seen->goal_id == 4 && seen->x_des_len == m;
    for (unsigned k = 0; at_goal && k < m; ++k) at_goal = seen->x_des[k] == good[k];
    printf("ros2_node: last state's goal_id %lld, x_des[0] %g: %s\n", seen->goal_id,
           seen->x_des_len ? seen->x_des[0] : NAN, at_goal ? "goal 4 in effect" : "not goal 4");
    ok = ok && at_goal;
  }
  printf("ros2_node: %s\n", ok ? "saw every topic" : "FAILED");
  return ok ? 0 : 1;
}

int main(int argc, char** argv) {
  if (argc < 8) {
    fprintf(stderr, "usage: ros2_node DOMAIN SECONDS echo|nothing|goals NX M NQ NODES [...]\n");
    return 2;
  }
  const int domain = atoi(argv[1]);
  const double seconds = atof(argv[2]);
  const char* mode = argv[3];
  const struct Expect e = {(unsigned)atoi(argv[4]), (unsigned)atoi(argv[5]),
                           (unsigned)atoi(argv[6]), (unsigned)atoi(argv[7])};
  const int goals = strcmp(mode, "goals") == 0;
  double good[8] = {0}, obstacle[8] = {0};
  if (e.m < 2 || e.m > 8 || (goals && argc != 8 + 2 * (int)e.m)) {
    fprintf(stderr, "ros2_node: goals needs M good and M in-obstacle values (2 <= M <= 8)\n");
    return 2;
  }
  for (unsigned k = 0; goals && k < e.m; ++k) {
    good[k] = atof(argv[8 + k]);
    obstacle[k] = atof(argv[8 + e.m + k]);
  }
  signal(SIGINT, onSignal);
  signal(SIGTERM, onSignal);
  /* Cyclone's defaults: CYCLONEDDS_URI is the only configuration (and SROS2's environment) */
  dds_qos_t* pq = sros2Qos();
  const dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, pq, NULL);
  if (pq) dds_delete_qos(pq);
  if (pp < 0) {
    fprintf(stderr, "ros2_node: participant: %s\n", dds_strretcode(pp));
    return 2;
  }
  dds_qos_t* q = ros2Qos();
  dds_qos_t* announced = ros2Qos();
  dds_qset_durability(announced, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_entity_t readers[kTopics];
  const dds_entity_t ws = dds_create_waitset(pp);
  for (int t = 0; t < kTopics; ++t) {
    const dds_entity_t topic = dds_create_topic(pp, kTypes[t], kNames[t], NULL, NULL);
    readers[t] = dds_create_reader(pp, topic, t == kHello ? announced : q, NULL);
    if (topic < 0 || readers[t] < 0) {
      fprintf(stderr, "ros2_node: reader of %s failed\n", kNames[t]);
      return 2;
    }
    dds_waitset_attach(ws, dds_create_readcondition(readers[t], DDS_ANY_STATE), t);
  }
  dds_delete_qos(q);
  dds_delete_qos(announced);
  dds_entity_t w1 = 0, w2 = 0;
  if (goals) {
    const dds_entity_t gt =
        dds_create_topic(pp, &cotrans_msg_dds__Goal__desc, "rt/cotrans/goal", NULL, NULL);
    w1 = goalWriter(pp, gt, 0);
    w2 = goalWriter(pp, gt, 1);
    if (w1 < 0 || w2 < 0) {
      fprintf(stderr, "ros2_node: goal writers failed\n");
      return 2;
    }
  }
  struct Seen seen;
  memset(&seen, 0, sizeof seen);
  int sent = 0;
  const double t0 = now();
  while (!stop_requested && !seen.done && now() - t0 < seconds) {
    dds_waitset_wait(ws, NULL, 0, DDS_MSECS(50));
    for (int t = 0; t < kTopics; ++t) takeAll(readers[t], t, &e, &seen);
    /* the team runs (a state arrived) and the plant's goal reader matched both writers */
    if (goals && !sent && seen.count[kState] > 0 && matched(w1) && matched(w2)) {
      publishGoals(w1, w2, e.m, good, obstacle);
      sent = 1;
    }
  }
  if (goals && !sent) printf("ros2_node: the goals were not sent (no state, or no goal reader)\n");
  const int rc = report(mode, &seen, readers, e.m, good);
  dds_delete(pp);
  return rc;
}
