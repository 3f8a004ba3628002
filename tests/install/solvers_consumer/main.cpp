// Links only cotrans::cotrans_solvers of a build without Ipopt: the SQP solves a tiny optimal
// control problem whose optimum is known, and Ipopt is absent from every place that tells it
// (COTRANS_HAS_IPOPT, availableSolvers, solverAvailable) and refused by makeSolver with the
// reason. Exits 0 when all of that holds.
#include <cmath>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <cotrans/solver/config.hpp>
#include <cotrans/solver/solver_factory.hpp>

namespace {

// x_{k+1} = x_k + u_k^3 (k = 0, 1), x_0 = 1, cost (u_0 - 1)^2 + (u_1 - 1)^2 + (x_2 - 3)^2:
// u = (1, 1), x = (1, 2, 3) makes the cost 0, its only minimum. w = [x0, u0, x1, u1, x2];
// rows: x0 - 1, the two dynamics rows Phi_k - x_{k+1}. Its Gauss-Newton Hessian is the cost's.
class TinyOcp final : public cotrans::Nlp {
 public:
  int numVariables() const override { return 5; }
  int numConstraints() const override { return 3; }
  void bounds(Eigen::VectorXd& w_lo, Eigen::VectorXd& w_hi, Eigen::VectorXd& g_lo,
              Eigen::VectorXd& g_hi) const override {
    const double inf = std::numeric_limits<double>::infinity();
    w_lo.setConstant(5, -inf);
    w_hi.setConstant(5, inf);
    w_lo(1) = w_lo(3) = -2.0;  // the inputs' bounds, inactive at the optimum
    w_hi(1) = w_hi(3) = 2.0;
    g_lo.setZero(3);
    g_hi.setZero(3);
  }
  void jacobianStructure(std::vector<int>& rows, std::vector<int>& cols) const override {
    rows = {0, 1, 1, 1, 2, 2, 2};
    cols = {0, 0, 1, 2, 2, 3, 4};
  }
  double objective(const Eigen::VectorXd& w) override {
    return sq(w(1) - 1.0) + sq(w(3) - 1.0) + sq(w(4) - 3.0);
  }
  void objectiveGradient(const Eigen::VectorXd& w, Eigen::VectorXd& grad) override {
    grad.setZero(5);
    grad(1) = 2.0 * (w(1) - 1.0);
    grad(3) = 2.0 * (w(3) - 1.0);
    grad(4) = 2.0 * (w(4) - 3.0);
  }
  void constraints(const Eigen::VectorXd& w, Eigen::VectorXd& g) override {
    g.resize(3);
    g(0) = w(0) - 1.0;
    g(1) = w(0) + w(1) * w(1) * w(1) - w(2);
    g(2) = w(2) + w(3) * w(3) * w(3) - w(4);
  }
  void jacobianValues(const Eigen::VectorXd& w, Eigen::VectorXd& values) override {
    values.resize(7);
    values << 1.0, 1.0, 3.0 * w(1) * w(1), -1.0, 1.0, 3.0 * w(3) * w(3), -1.0;
  }
  bool hessianStructure(std::vector<int>& rows, std::vector<int>& cols) const override {
    rows = {1, 3, 4};
    cols = {1, 3, 4};
    return true;
  }
  void hessianValues(const Eigen::VectorXd& /*w*/, double objective_factor,
                     const Eigen::VectorXd& /*lambda*/, Eigen::VectorXd& values) override {
    values.setConstant(3, 2.0 * objective_factor);
  }
  bool ocpLayout(cotrans::OcpLayout& layout) const override {
    layout = cotrans::interleavedLayout(2, 1, 1, 0, 1);
    return true;
  }

 private:
  static double sq(double v) { return v * v; }
};

}  // namespace

int main() {
  int bad = 0;
  auto check = [&bad](bool ok, const std::string& what) {
    std::cout << (ok ? "ok:   " : "FAIL: ") << what << "\n";
    if (!ok) ++bad;
  };

  check(COTRANS_HAS_IPOPT == 0, "COTRANS_HAS_IPOPT is 0");
  const std::vector<std::string> names = cotrans::availableSolvers();
  std::string listed;
  for (const std::string& n : names) listed += " " + n;
  check(names == std::vector<std::string>{"sqp", "sqp-rti"}, "availableSolvers():" + listed);
  check(!cotrans::solverAvailable("ipopt"), "solverAvailable(\"ipopt\") is false");
  check(cotrans::solverAvailable("sqp") && cotrans::solverAvailable("sqp-rti"),
        "solverAvailable(\"sqp\"), solverAvailable(\"sqp-rti\")");

  std::string refusal;
  try {
    cotrans::makeSolver("ipopt", cotrans::NlpSolverSettings{});
  } catch (const std::invalid_argument& e) {
    refusal = e.what();
  }
  check(refusal == "cotrans was built without Ipopt (COTRANS_WITH_IPOPT=OFF); use sqp or sqp-rti",
        "makeSolver(\"ipopt\") throws std::invalid_argument: " + refusal);

  TinyOcp nlp;
  cotrans::NlpPoint start;
  start.w.setConstant(5, 0.5);
  start.lambda_g.setZero(3);
  start.z_lo.setZero(5);
  start.z_hi.setZero(5);
  const std::unique_ptr<cotrans::NlpSolver> sqp =
      cotrans::makeSolver("sqp", cotrans::NlpSolverSettings{});
  const cotrans::NlpSolveResult r = sqp->solve(nlp, start);
  const Eigen::VectorXd& w = r.point.w;
  Eigen::VectorXd expected(5);
  expected << 1.0, 1.0, 2.0, 1.0, 3.0;
  const double err = w.size() == 5 ? (w - expected).lpNorm<Eigen::Infinity>() : 1.0;
  std::cout << "sqp: " << cotrans::toString(r.status) << " in " << r.iterations
            << " iterations, objective " << r.objective << ", |w - w*|_inf " << err << "\n";
  check(sqp->name() == "sqp", "makeSolver(\"sqp\") is the SQP");
  check(r.ok() && err < 1e-6 && std::abs(r.objective) < 1e-10,
        "the SQP reaches the known optimum w* = (1, 1, 2, 1, 3)");
  return bad == 0 ? 0 : 1;
}
