# A new object goal for the running team (cotrans idl/cotrans.idl, Goal_). Topic
# rt/cotrans/goal (ROS 2: /cotrans/goal). The plant validates it (docs/transport.md, "ROS 2 out
# of the box"); a valid goal is in effect from the next sampling instant and echoed in
# MeasuredState's x_des and goal_id.
int64 id              # the sender's id of the goal
float64[] x_des       # the object's goal pose, m task coordinates (the scenario's object.task)
