// Scenarios from files, YAML text and Python dicts (through YAML text and the library's own
// reader, so validation and error messages are those of scenario files), and back.
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <yaml-cpp/yaml.h>

#include "bindings.hpp"
#include "cotrans/io/scenario_generator.hpp"
#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/problem/spec_checker.hpp"

namespace py = pybind11;

namespace cotrans::python {

namespace {

YAML::Node toYamlNode(const py::handle& obj, const std::string& path);

YAML::Node mapToYaml(const py::dict& d, const std::string& path) {
  YAML::Node n(YAML::NodeType::Map);
  for (const auto& kv : d) {
    if (!py::isinstance<py::str>(kv.first))
      throw py::type_error(path + ": keys must be strings, got " +
                           std::string(py::str(kv.first.get_type().attr("__name__"))));
    const std::string key = kv.first.cast<std::string>();
    n[key] = toYamlNode(kv.second, path.empty() ? key : path + "." + key);
  }
  return n;
}

YAML::Node listToYaml(const py::sequence& s, const std::string& path) {
  YAML::Node n(YAML::NodeType::Sequence);
  const std::size_t size = py::len(s);
  for (std::size_t k = 0; k < size; ++k)
    n.push_back(toYamlNode(s[k], path + "[" + std::to_string(k) + "]"));
  // a list of numbers on one line, as the shipped scenarios write vectors
  bool scalars = true;
  for (const YAML::Node& e : n) scalars = scalars && e.IsScalar();
  if (scalars) n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

// one Python value as a YAML node: dict, list/tuple (numpy arrays through tolist), bool, int,
// float (inf as .inf), str, None; anything else is a TypeError naming the path
YAML::Node toYamlNode(const py::handle& obj, const std::string& path) {
  if (obj.is_none()) return YAML::Node(YAML::NodeType::Null);
  if (py::isinstance<py::bool_>(obj)) return YAML::Node(obj.cast<bool>());
  if (py::isinstance<py::int_>(obj)) return YAML::Node(obj.cast<long long>());
  if (py::isinstance<py::float_>(obj)) return YAML::Node(obj.cast<double>());
  if (py::isinstance<py::str>(obj)) return YAML::Node(obj.cast<std::string>());
  if (py::isinstance<py::dict>(obj)) return mapToYaml(obj.cast<py::dict>(), path);
  if (py::isinstance<py::list>(obj) || py::isinstance<py::tuple>(obj))
    return listToYaml(obj.cast<py::sequence>(), path);
  if (py::hasattr(obj, "tolist")) return toYamlNode(obj.attr("tolist")(), path);  // numpy
  throw py::type_error((path.empty() ? std::string("scenario") : path) +
                       ": dict, list, number, bool, str or None expected, got " +
                       std::string(py::str(obj.get_type().attr("__name__"))));
}

// a YAML scalar as the Python value it reads as: bool, int, float, else str (expressions such
// as pi/4 stay text, which the scenario reader evaluates)
py::object scalarToPython(const YAML::Node& n) {
  const std::string& s = n.Scalar();
  if (n.Tag() == "!") return py::str(s);  // quoted in the text
  if (s == "true") return py::bool_(true);
  if (s == "false") return py::bool_(false);
  long long i = 0;
  if (YAML::convert<long long>::decode(n, i)) return py::int_(i);
  double d = 0.0;
  if (YAML::convert<double>::decode(n, d)) return py::float_(d);
  return py::str(s);
}

py::object toPython(const YAML::Node& n) {
  if (n.IsMap()) {
    py::dict d;
    for (const auto& kv : n) d[py::str(kv.first.Scalar())] = toPython(kv.second);
    return d;
  }
  if (n.IsSequence()) {
    py::list l;
    for (const YAML::Node& e : n) l.append(toPython(e));
    return l;
  }
  if (n.IsScalar()) return scalarToPython(n);
  return py::none();
}

}  // namespace

std::string dictToYaml(const py::dict& d) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);  // every double read back bit for bit
  out << mapToYaml(d, "");
  if (!out.good()) throw std::invalid_argument("scenario dict: " + out.GetLastError());
  return std::string(out.c_str()) + "\n";
}

py::dict yamlToDict(const std::string& yaml) {
  const YAML::Node n = YAML::Load(yaml);
  if (!n.IsMap()) throw std::invalid_argument("a YAML map expected");
  return toPython(n).cast<py::dict>();
}

void bindErrors(py::module_& m) {
  // the library's message as it is: "<source>[:<line>]: <field path>: <what was expected>"
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ScenarioError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const YAML::Exception& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  m.attr("ScenarioError") = py::handle(PyExc_ValueError);
}

namespace {

py::list obstaclesToPython(const Scenario& sc) {
  py::list l;
  for (const Ellipsoid& o : sc.obstacles()) {
    py::dict d;
    d["center"] = Eigen::Vector3d(o.center);
    d["semi_axes"] = Eigen::Vector3d(o.semi_axes);
    d["R"] = Eigen::Matrix3d(o.R);
    l.append(d);
  }
  return l;
}

std::vector<Eigen::VectorXd> startConfigurations(const Scenario& sc) {
  std::vector<Eigen::VectorXd> q;
  for (const VecJ<double>& qi : sc.q0()) q.emplace_back(qi);
  return q;
}

void bindScenarioFields(py::class_<Scenario>& c) {
  c.def_property_readonly("name", &Scenario::name)
      .def_property_readonly("source", &Scenario::source,
                             "where it was loaded from (a file name), for messages")
      .def_property_readonly("dt", &Scenario::dt, "sampling period h [s]")
      .def_property_readonly("duration", &Scenario::duration, "simulated time of a run [s]")
      .def_property_readonly("plant_dt", &Scenario::plant_dt, "plant step [s]")
      .def_property_readonly("plant", [](const Scenario& s) { return s.spec().plant.type; })
      .def_property_readonly("num_agents", &Scenario::numAgents)
      .def_property_readonly(
          "robots", [](const Scenario& s) { return s.team().robots; },
          "the plant's robots (copies), agent 1 first")
      .def_property_readonly("q0", &startConfigurations, "each agent's start configuration")
      .def_property_readonly(
          "x_des", [](const Scenario& s) { return Eigen::VectorXd(s.x_des()); },
          "the object's goal pose (task coordinates)")
      .def_property_readonly("task_components",
                             [](const Scenario& s) {
                               std::vector<std::string> names;
                               for (TaskComponent k : s.team().object.task)
                                 names.push_back(poseName(k));
                               return names;
                             })
      .def_property_readonly("obstacles", &obstaclesToPython,
                             "each obstacle: center, semi_axes, R (world frame)");
}

}  // namespace

void bindScenario(py::module_& m) {
  py::class_<Scenario> c(m, "Scenario",
                         "A validated, immutable scenario (cotrans::Scenario): edit it as a dict "
                         "(to_dict, scenario_from_dict)");
  bindScenarioFields(c);
  c.def(
       "to_yaml", [](const Scenario& s, bool expand) { return scenarioToYaml(s, {expand}); },
       py::arg("expand_robots") = false,
       "the effective scenario as YAML: every field written, defaults filled in")
      .def(
          "to_dict", [](const Scenario& s) { return yamlToDict(scenarioToYaml(s)); },
          "the effective scenario as a dict (scenario_from_dict gives the same scenario back)")
      .def("digest", &scenarioDigest, "64-bit FNV-1a hash of to_yaml()")
      // pickled as its effective YAML (URDF robots as their chains): multiprocessing, copy
      .def(py::pickle(
          [](const Scenario& s) { return py::make_tuple(scenarioToYaml(s), s.source()); },
          [](const py::tuple& t) {
            if (t.size() != 2) throw py::value_error("Scenario: a pickled (yaml, source) expected");
            return loadScenarioString(t[0].cast<std::string>(), t[1].cast<std::string>());
          }))
      .def("__repr__", [](const Scenario& s) {
        return "<cotrans.Scenario '" + s.name() + "': " + std::to_string(s.numAgents()) +
               " agents, " + std::to_string(s.duration()) + " s>";
      });
  m.def("load_scenario", &loadScenarioFile, py::arg("path"),
        "reads and builds a scenario file; ValueError names the file, line and field");
  m.def("load_scenario_string", &loadScenarioString, py::arg("yaml"),
        py::arg("source") = std::string("<string>"), "the same for YAML text");
  m.def("paper_scenario", &paperScenario, "the built-in scenarios/paper.yaml");
  m.def("paper_scenario_yaml", [] { return std::string(paperScenarioYaml()); });
  m.def("dict_to_yaml", &dictToYaml, py::arg("d"),
        "the YAML text scenario_from_dict reads (its line numbers are those of errors)");
  m.def("yaml_to_dict", &yamlToDict, py::arg("yaml"));
  m.def(
      "scaling_scenario",
      [](int agents, double duration) {
        const ScenarioSpec s = scalingScenario(agents, duration);
        return buildScenario(s, "scaling team");
      },
      py::arg("agents"), py::arg("duration") = 20.0,
      "the scaling study's team of `agents` (2..16) of the paper's robots around a plate sized "
      "for them (docs/scaling.md); ValueError out of range");
}

}  // namespace cotrans::python
