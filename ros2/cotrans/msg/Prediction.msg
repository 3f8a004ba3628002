# One agent's transmitted plan (cotrans idl/cotrans.idl, Prediction_). Topic rt/cotrans/prediction.
int32 sender          # agent index, 0 = the leader
int64 sequence_number # per-sender counter
int32 sample          # sampling instant j the plan starts at
float64 stamp         # t_j [s]
uint32 nq             # joints of the sender
uint32 m              # task dimension
float64[] q_hat       # nodes k = 0..N, nq each, node-major
float64[] qd_hat      # nodes k = 0..N, nq each
float64[] x_o1        # leader only: the object's predicted pose, m per node
float64[] v_o1        # leader only: the object's predicted velocity, m per node
uint64 scenario_digest # the sender's effective scenario (FNV-1a 64)
int32 epoch           # team configuration (docs/transport.md, Failover): +1 at every failover, rejoin
int32[] live          # live agents by priority, 0-based; live[0] leads (empty with epoch 0: all)
int32[] passive       # robots of dead agents, ascending
