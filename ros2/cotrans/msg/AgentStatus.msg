# An agent's input for a sampling instant and its solver's report (cotrans idl/cotrans.idl,
# AgentStatus_). Topic rt/cotrans/status.
int32 sender
int32 sample
float64 stamp
float64[] u                  # task-space wrench applied over [t_j, t_j + h)
float64[] u_plan             # the plan's inputs u_0..u_{K-1} (K <= the horizon N), m each
float64 solve_ms
float64 preparation_ms
float64 feedback_ms
int32 iterations
string solver_status
string fallback              # none, shifted-plan, brake, hold
float64 tracking_residual
bool infeasible
bool leader_plan_infeasible
bool holding                 # the agent holds the team: a peer is missing or stale
int32 stale_predictions      # higher-priority predictions read shifted at this instant
int32 missing_predictions    # higher-priority predictions too old or absent at this instant
# the fault injector's and the receiver's events since the previous status
int32 sent                   # predictions handed to the transport
int32 dropped
int32 delayed
int32 duplicated
int32 reordered              # held back behind the next one
int32 duplicates_ignored     # received again (same sequence number)
int32 out_of_order_ignored   # received after a newer one
int32[] rejected             # samples this agent dropped as invalid, per reason
uint64 scenario_digest       # the agent's effective scenario (FNV-1a 64)
int32 epoch                  # the team configuration the input was computed in
int32[] live                 # live agents by priority, 0-based (empty with epoch 0: all)
int32[] passive              # robots of dead agents, ascending
