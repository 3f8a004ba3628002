# The plant's measured team state at a sampling instant (cotrans idl/cotrans.idl,
# MeasuredState_). Topic rt/cotrans/state.
int32 sample          # sampling instant j
float64 stamp         # t_j [s]
float64[] x           # [q_1; qd_1; ...; q_N; qd_N]
float64[] u           # inputs applied over [t_j-1, t_j), m per agent
int32[] applied       # per agent, whose input: 0 its own, 1 its kept plan, 2 the plant's stop, 3 the brake, 4 passive
bool done             # the run is over: agents exit
uint64 scenario_digest # the plant's effective scenario (FNV-1a 64)
float64[] x_des       # the object goal in effect from this instant, m task coordinates (empty when done)
int64 goal_id         # the id of that goal's Goal message (0: the scenario's own goal)
