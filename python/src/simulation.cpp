// Simulation and evaluation.
#include "bindings.hpp"
#include "planning_types.hpp"
#include "toothprep/simulation.hpp"

namespace toothprep::python {

namespace {
py::dict stats_dict(const simulation::DeviationStats<double>& s) {
  py::dict d;
  d["count"] = s.count;
  d["min_mm"] = s.min_mm;
  d["max_mm"] = s.max_mm;
  d["rmse_mm"] = s.rmse_mm;
  d["p90_abs_mm"] = s.p90_abs_mm;
  d["mean_mm"] = s.mean_mm;
  std::vector<double> edges(s.histogram.edges_mm.begin(), s.histogram.edges_mm.end());
  d["histogram_edges_mm"] = edges;
  d["histogram_counts"] = s.histogram.counts;
  return d;
}
py::dict report_dict(const simulation::DeviationReport<double>& r) {
  py::dict d;
  d["convention"] = r.convention;
  d["in_situ"] = stats_dict(r.in_situ.stats);
  d["best_fit"] = stats_dict(r.best_fit.stats);
  Eigen::Matrix<double, 4, 4, Eigen::RowMajor> M = r.best_fit_icp.X_TS.matrix();
  d["best_fit_transform"] = py::array_t<double>({4, 4}, M.data());
  d["signed_mm"] = r.in_situ.signed_mm;
  return d;
}
}  // namespace

void bind_simulation(py::module_& m) {
  m.def(
      "simulate",
      [](const PyPlan& plan, const VArray& stock_V, const FArray& stock_F, std::optional<std::pair<VArray, FArray>> neighbours,
         double resolution_mm) {
        const TriMesh<double> stock = copy_mesh(stock_V, stock_F);
        std::vector<TriMesh<double>> nb;
        if (neighbours) nb.push_back(copy_mesh(neighbours->first, neighbours->second));
        simulation::SimulationOptions<double> so;
        so.resolution_mm = resolution_mm;
        simulation::SimulationResult<double> sim;
        {
          py::gil_scoped_release release;
          sim = simulation::simulate_preparation(plan.toolpath, stock, nb, so);
        }
        TriMesh<double> prepared_S = transformed(sim.prepared_T, plan.toolpath.X_ST);
        py::dict d;
        d["V"] = to_numpy(std::move(prepared_S.V));
        d["F"] = to_numpy(std::move(prepared_S.F));
        d["removed_mm3"] = sim.removal.removed_total_mm3;
        d["neighbour_intersection_mm3"] = sim.removal.neighbour_intersection_mm3;
        d["removal_rate_mm3_s"] = sim.removal.mrr_mm3_s;
        py::dict by_stage;
        for (int s = 0; s < 7; ++s) by_stage[py::str(std::string(to_string(static_cast<Segment>(s))))] = sim.removal.removed_by_segment_mm3[std::size_t(s)];
        d["removed_by_stage_mm3"] = by_stage;
        return d;
      },
      py::arg("plan"), py::arg("stock_V"), py::arg("stock_F"), py::kw_only(), py::arg("neighbours") = py::none(),
      py::arg("resolution_mm") = 0.02,
      "Simulates material removal of `plan` on the stock (the unprepared tooth, scan frame). Returns a dict with the "
      "simulated prepared tooth (V, F, scan frame), removed volume per stage and the neighbour intersection volume.");
  m.def(
      "evaluate",
      [](const VArray& design_V, const FArray& design_F, const VArray& prepared_V, const FArray& prepared_F) {
        const MeshView<double> design = view_of(design_V, design_F), prepared = view_of(prepared_V, prepared_F);
        simulation::DeviationReport<double> r;
        {
          py::gil_scoped_release release;
          r = simulation::evaluate_deviation<double>(design, prepared, Isometry3<double>::Identity());
        }
        return report_dict(r);
      },
      py::arg("design_V"), py::arg("design_F"), py::arg("prepared_V"), py::arg("prepared_F"),
      "Signed deviation of the prepared tooth against the design (positive = material left, negative = over-reduction): "
      "min, max, RMSE and 90 % absolute deviation in situ (same frame) and after best-fit ICP.");
}

}  // namespace toothprep::python
