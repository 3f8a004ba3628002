#!/usr/bin/python3
"""The installed package works on its own (CTest install.python_package): imported from the
prefix given as argv[1], it loads the installed paper scenario and runs it briefly."""
import os
import sys

import cotrans

prefix = os.path.realpath(sys.argv[1])
assert os.path.realpath(cotrans.__file__).startswith(prefix), cotrans.__file__
assert os.path.realpath(cotrans._cotrans.__file__).startswith(prefix), cotrans._cotrans.__file__
sc = cotrans.load_scenario(os.path.join(prefix, "share", "cotrans", "scenarios", "paper.yaml"))
assert sc.to_yaml() == cotrans.paper_scenario().to_yaml()
run = cotrans.run(sc, solver="sqp-rti", duration=1.0)
assert run.summary["steps"] == 10 and run.constraints_held, run.summary
print("installed package at", os.path.dirname(cotrans.__file__), "ran", run)
