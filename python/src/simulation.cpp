// Simulation and evaluation: material removal, the signed deviation (the paper's Table I) and deviation maps.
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
  d["mean_mm"] = s.mean_mm;
  d["mean_abs_mm"] = s.mean_abs_mm;
  d["rmse_mm"] = s.rmse_mm;
  d["p90_abs_mm"] = s.p90_abs_mm;
  d["histogram_edges_mm"] = vec_to_numpy(std::vector<double>(s.histogram.edges_mm.begin(), s.histogram.edges_mm.end()));
  std::vector<std::int64_t> counts(s.histogram.counts.begin(), s.histogram.counts.end());
  d["histogram_counts"] = vec_to_numpy(std::move(counts));
  return d;
}
py::dict report_dict(simulation::DeviationReport<double>&& r) {
  py::dict d;
  d["convention"] = r.convention;
  d["in_situ"] = stats_dict(r.in_situ.stats);
  d["best_fit"] = stats_dict(r.best_fit.stats);
  d["best_fit_transform"] = mat4(r.best_fit_icp.X_TS);
  d["points"] = to_numpy(MatX3<double>(r.in_situ.points));
  d["signed_mm"] = vec_to_numpy(std::move(r.in_situ.signed_mm));
  d["best_fit_signed_mm"] = vec_to_numpy(std::move(r.best_fit.signed_mm));
  return d;
}
}  // namespace

void bind_simulation(py::module_& m) {
  m.def(
      "simulate",
      [](const PyPlan& plan, const VArray& stock_V, const FArray& stock_F, std::optional<MeshArg> neighbours, double resolution_mm,
         int threads) {
        const TriMesh<double> stock = copy_mesh(stock_V, stock_F);
        std::vector<TriMesh<double>> nb;
        if (neighbours) nb.push_back(copy_mesh(neighbours->first, neighbours->second));
        simulation::SimulationOptions<double> so;
        so.resolution_mm = resolution_mm;
        so.threads = threads_of(threads);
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
        d["neighbours_checked"] = sim.removal.neighbours_checked;
        d["neighbour_contact_points"] = vec_to_numpy(std::vector<std::size_t>(sim.removal.neighbour_contact_points.begin(),
                                                                              sim.removal.neighbour_contact_points.end()));
        d["removal_rate_mm3_s"] = vec_to_numpy(std::vector<double>(sim.removal.mrr_mm3_s.begin(), sim.removal.mrr_mm3_s.end()));
        py::dict by_stage;
        for (int s = 0; s < 7; ++s)
          by_stage[py::str(std::string(to_string(static_cast<Segment>(s))))] = sim.removal.removed_by_segment_mm3[std::size_t(s)];
        d["removed_by_stage_mm3"] = by_stage;
        return d;
      },
      py::arg("plan"), py::arg("stock_V"), py::arg("stock_F"), py::kw_only(), py::arg("neighbours") = py::none(),
      py::arg("resolution_mm") = 0.02, py::arg("threads") = 0,
      "Simulates material removal of `plan` on the stock (the unprepared tooth, scan frame) with a tri-dexel grid of "
      "`resolution_mm`. Returns a dict: the simulated prepared tooth V, F (scan frame), removed_mm3, removed_by_stage_mm3, "
      "removal_rate_mm3_s (per point), and the swept bur against `neighbours` ((V, F), closed crowns): "
      "neighbours_checked, neighbour_intersection_mm3, neighbour_contact_points (indices). `threads` 0 = all hardware "
      "threads, 1 = the calling thread; results do not depend on it.");
  m.def(
      "evaluate",
      [](const VArray& design_V, const FArray& design_F, const VArray& prepared_V, const FArray& prepared_F) {
        const MeshView<double> design = view_of(design_V, design_F), prepared = view_of(prepared_V, prepared_F);
        simulation::DeviationReport<double> r;
        {
          py::gil_scoped_release release;
          r = simulation::evaluate_deviation<double>(design, prepared, Isometry3<double>::Identity());
        }
        return report_dict(std::move(r));
      },
      py::arg("design_V"), py::arg("design_F"), py::arg("prepared_V"), py::arg("prepared_F"),
      "Signed deviation of the prepared tooth against the design (positive = material left, negative = over-reduction), "
      "in situ (same frame) and after best-fit ICP: per frame count, min, max, mean, RMSE, 90 % absolute deviation and a "
      "histogram (edges and counts as numpy arrays), the design samples `points` (n, 3) and their `signed_mm` (n,).");
  m.def(
      "deviation_map",
      [](const VArray& design_V, const FArray& design_F, const VArray& prepared_V, const FArray& prepared_F, std::optional<DArray> X_PD,
         double range_mm) {
        if (!(range_mm > 0)) throw InputError("deviation_map: range_mm must be > 0");
        const MeshView<double> design = view_of(design_V, design_F), prepared = view_of(prepared_V, prepared_F);
        const Isometry3<double> X = X_PD ? iso_of(*X_PD, "X_PD") : Isometry3<double>::Identity();
        simulation::DeviationMapOptions<double> o;
        o.range_mm = range_mm;
        simulation::DeviationMap<double> map;
        {
          py::gil_scoped_release release;
          const AabbTree<double> tree(prepared);
          map = simulation::deviation_map<double>(design, tree, X, o);
        }
        Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 3, Eigen::RowMajor> C = map.colours.template cast<std::uint8_t>();
        py::list legend;
        for (const auto& s : map.legend) legend.append(py::make_tuple(s.value_mm, py::make_tuple(s.rgb[0], s.rgb[1], s.rgb[2])));
        py::dict d;
        d["vertex_mm"] = vec_to_numpy(std::move(map.vertex_mm));
        d["colours"] = to_numpy(std::move(C));
        d["legend"] = legend;
        d["range_mm"] = map.range_mm;
        d["convention"] = map.convention;
        d["stats"] = stats_dict(map.stats);
        return d;
      },
      py::arg("design_V"), py::arg("design_F"), py::arg("prepared_V"), py::arg("prepared_F"), py::kw_only(), py::arg("X_PD") = py::none(),
      py::arg("range_mm") = 0.3,
      "The deviation as a colour map on the design: per design vertex the signed deviation from the prepared tooth "
      "(`vertex_mm` (n,), mm; + material left, - over-reduction) and its colour (`colours` (n, 3) uint8; blue -range, "
      "grey 0, red +range, clamped), the legend as (value_mm, (r, g, b)) stops and the statistics of the vertex values. "
      "X_PD (4x4) places the design in the prepared tooth's frame (default identity: in situ).");
}

}  // namespace toothprep::python
