# A process's announcement of itself and its scenario (cotrans idl/cotrans.idl, Hello_).
# Topic rt/cotrans/hello, written once at startup (transient local).
int32 sender             # -1 the plant, else the agent index
uint64 scenario_digest   # FNV-1a 64 of the effective scenario's YAML (scenarioToYaml)
string scenario          # the scenario's name
string source            # where it was loaded from (file, built-in)
