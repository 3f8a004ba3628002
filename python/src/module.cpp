#include "bindings.hpp"

PYBIND11_MODULE(_cotrans, m) {
  m.doc() = "cotrans: decentralized cooperative object transportation with NMPC (C++ core)";
  m.attr("__version__") = COTRANS_VERSION;
  cotrans::python::bindErrors(m);
  cotrans::python::bindRobot(m);
  cotrans::python::bindScenario(m);
  cotrans::python::bindRun(m);
}
