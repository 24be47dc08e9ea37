// The contact kernels over numpy arrays: cutter objects (from the bur catalogue or by their dimensions), a
// mesh prepared for queries, and batch drop-cutter / push-cutter (the GIL released, on `threads` threads).
#include "bindings.hpp"
#include "toothprep/contact.hpp"
#include "toothprep/contact/bur_catalogue.hpp"

namespace toothprep::python {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct PyCutter {
  CutterSpec spec;
  std::string code;
  std::string label;
};

PyCutter cutter_of(const CutterSpec& s) {
  // Validates the dimensions as the kernels will.
  visit_cutter(s, [](const auto&) { return 0; });
  return PyCutter{s, "", describe_cutter(s)};
}

struct PyContactMesh {
  ContactMesh<double> mesh;
  Isometry3<double> X_TM = Isometry3<double>::Identity();
  std::size_t faces = 0;
};

/// The contacts of a batch as numpy arrays: hit (n,) bool, cl and cc (n, 3) (NaN where no contact),
/// type (n,) int8 (-1 none, 0 facet, 1 edge, 2 vertex), face (n,) int32 (-1 none), lambda (n,).
py::dict contacts_dict(const std::vector<std::optional<Contact<double>>>& r) {
  const auto n = static_cast<Eigen::Index>(r.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  MatX3<double> cl(n, 3), cc(n, 3);
  Eigen::VectorXd lambda(n);
  std::vector<std::int8_t> type(r.size(), -1);
  std::vector<int> face(r.size(), -1);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& c = r[static_cast<std::size_t>(i)];
    if (c) {
      cl.row(i) = c->cl.transpose();
      cc.row(i) = c->cc.transpose();
      lambda(i) = c->lambda;
      type[static_cast<std::size_t>(i)] = static_cast<std::int8_t>(c->type);
      face[static_cast<std::size_t>(i)] = c->face;
    } else {
      cl.row(i).setConstant(nan);
      cc.row(i).setConstant(nan);
      lambda(i) = nan;
    }
  }
  py::array_t<bool> hit(static_cast<py::ssize_t>(r.size()));
  auto h = hit.mutable_unchecked<1>();
  for (std::size_t i = 0; i < r.size(); ++i) h(static_cast<py::ssize_t>(i)) = r[i].has_value();
  py::dict d;
  d["hit"] = hit;
  d["cl"] = to_numpy(std::move(cl));
  d["cc"] = to_numpy(std::move(cc));
  d["lambda"] = to_numpy(std::move(lambda));
  d["type"] = vec_to_numpy(std::move(type));
  d["face"] = vec_to_numpy(std::move(face));
  return d;
}

std::vector<Vec2<double>> xy_of(const DArray& a, const char* name) {
  if (a.ndim() != 2 || a.shape(1) != 2) throw py::value_error(std::string(name) + " must have shape (n, 2)");
  std::vector<Vec2<double>> out(static_cast<std::size_t>(a.shape(0)));
  const double* p = a.data();
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = Vec2<double>(p[2 * i], p[2 * i + 1]);
    if (!out[i].allFinite()) throw py::value_error(std::string(name) + " has a non-finite row " + std::to_string(i));
  }
  return out;
}

}  // namespace

void bind_contact(py::module_& m) {
  py::class_<PyCutter>(m, "Cutter",
                       "A bur as the contact kernels model it: a solid of revolution about +z, tip at height 0, profile "
                       "radius R(h) for h in [0, flute_length_mm] (mm). Make one from a catalogue code or description "
                       "(Cutter('856-016'), Cutter('SF-10'), Cutter('flat:d=1.0,l=4.0')) or by its dimensions "
                       "(Cutter.flat(d, l), ball, bull, taper_flat, taper_round).")
      .def(py::init([](const std::string& bur) {
             const Bur b = resolve_bur(bur_catalogue(), bur);
             PyCutter c = cutter_of(b.spec);
             c.code = b.code;
             c.label = b.label;
             return c;
           }),
           py::arg("bur"),
           "A cutter from a bur catalogue code (e.g. '856-016', '6856.314.016', 'round-end-taper-016', 'SF-10') or a "
           "description 'kind:d=..,l=..,rc=..,angle=..'. Raises InputError with the valid choices.")
      .def_static("flat", [](double d, double l) { return cutter_of(CutterSpec{CutterKind::flat, d / 2, l, 0, 0}); }, py::arg("d"),
                  py::arg("l") = 4.0, "Flat-end cylinder of diameter d and flute length l (mm).")
      .def_static("ball", [](double d, double l) { return cutter_of(CutterSpec{CutterKind::ball, d / 2, l, d / 2, 0}); }, py::arg("d"),
                  py::arg("l") = 4.0, "Ball-end cylinder of diameter d (the ball's) and flute length l (mm).")
      .def_static("bull", [](double d, double rc, double l) { return cutter_of(CutterSpec{CutterKind::bull, d / 2, l, rc, 0}); },
                  py::arg("d"), py::arg("rc"), py::arg("l") = 4.0,
                  "Corner-radius cylinder of diameter d, corner radius rc (0 < rc <= d/2) and flute length l (mm).")
      .def_static("taper_flat",
                  [](double d, double angle_deg, double l) { return cutter_of(CutterSpec{CutterKind::taper_flat, d / 2, l, 0, angle_deg * kPi / 180}); },
                  py::arg("d"), py::arg("angle_deg"), py::arg("l") = 4.0,
                  "Flat-end taper: tip diameter d, flank half angle angle_deg (degrees, < 45), flute length l (mm).")
      .def_static("taper_round",
                  [](double d, double angle_deg, double l) {
                    return cutter_of(CutterSpec{CutterKind::taper_round, d / 2, l, d / 2, angle_deg * kPi / 180});
                  },
                  py::arg("d"), py::arg("angle_deg"), py::arg("l") = 4.0,
                  "Round-end taper: tip sphere diameter d, flank half angle angle_deg (degrees, < 45), flute length l (mm).")
      .def_property_readonly("kind", [](const PyCutter& c) { return std::string(to_string(c.spec.kind)); },
                             "flat, ball, bull, taper_flat or taper_round")
      .def_property_readonly("radius_mm", [](const PyCutter& c) { return c.spec.radius_mm; },
                             "tip radius (flat, bull, taper_flat), ball radius (ball) or tip sphere radius (taper_round), mm")
      .def_property_readonly("flute_length_mm", [](const PyCutter& c) { return c.spec.flute_length_mm; })
      .def_property_readonly("corner_radius_mm", [](const PyCutter& c) { return c.spec.corner_radius_mm; })
      .def_property_readonly("half_angle_deg", [](const PyCutter& c) { return c.spec.half_angle_rad * 180 / kPi; })
      .def_property_readonly("max_radius_mm", [](const PyCutter& c) {
        return visit_cutter(c.spec, [](const auto& k) { return static_cast<double>(k.max_radius()); });
      }, "the largest radius of the flute (at its top), mm")
      .def_property_readonly("code", [](const PyCutter& c) { return c.code; }, "the catalogue code it was made from, or ''")
      .def_property_readonly("label", [](const PyCutter& c) { return c.label; }, "a description in clinicians' terms")
      .def_property_readonly("spec", [](const PyCutter& c) {
        std::string s = std::string(to_string(c.spec.kind)) + ":d=" + std::to_string(2 * c.spec.radius_mm) + ",l=" + std::to_string(c.spec.flute_length_mm);
        if (c.spec.kind == CutterKind::bull) s += ",rc=" + std::to_string(c.spec.corner_radius_mm);
        if (c.spec.kind == CutterKind::taper_flat || c.spec.kind == CutterKind::taper_round)
          s += ",angle=" + std::to_string(c.spec.half_angle_rad * 180 / kPi);
        return s;
      }, "the cutter as a description string, accepted wherever a bur is")
      .def("radius_at_height", [](const PyCutter& c, const DArray& h) {
        std::vector<double> out(static_cast<std::size_t>(h.size()));
        visit_cutter(c.spec, [&](const auto& k) {
          for (std::size_t i = 0; i < out.size(); ++i) out[i] = k.radius_at_height(h.data()[i]);
          return 0;
        });
        return vec_to_numpy(std::move(out));
      }, py::arg("h"), "Profile radius at heights h above the tip (array-like, mm); 0 outside [0, flute_length_mm].")
      .def("__repr__", [](const PyCutter& c) { return "<Cutter " + (c.code.empty() ? std::string() : c.code + " ") + c.label + ">"; });

  m.def(
      "bur_catalogue",
      [] {
        py::list out;
        for (const auto& s : bur_catalogue().shapes) {
          py::dict d;
          d["figure"] = s.figure;
          d["iso_shape"] = s.iso_shape;
          d["name"] = s.name;
          d["use"] = s.use;
          d["kind"] = std::string(to_string(s.kind));
          d["working_length_mm"] = s.working_length_mm ? py::object(py::float_(*s.working_length_mm)) : py::object(py::none());
          d["half_angle_deg"] = s.half_angle_deg;
          d["corner_radius_mm"] = s.corner_radius_mm;
          d["sizes"] = s.sizes;
          py::list codes;
          for (const auto& z : s.sizes) codes.append(s.figure + "-" + z);
          d["codes"] = codes;
          out.append(d);
        }
        for (const auto& a : bur_catalogue().aliases) {
          py::dict d;
          d["code"] = a.code;
          d["bur"] = a.bur;
          d["about"] = a.about;
          out.append(d);
        }
        return out;
      },
      "The shipped bur catalogue: one dict per shape (figure, iso_shape, name, use, kind, working_length_mm, "
      "half_angle_deg, corner_radius_mm, sizes, codes) and one per alias (code, bur, about).");

  py::class_<PyContactMesh>(m, "ContactMesh",
                            "A mesh prepared once for contact queries (topology and AABB tree, in the tool frame T: +z is the "
                            "tool axis). Immutable; queries run on many threads.")
      .def(py::init([](const VArray& V, const FArray& F, std::optional<DArray> X_TM) {
             PyContactMesh c;
             if (X_TM) c.X_TM = iso_of(*X_TM, "X_TM");
             const MeshView<double> mesh = view_of(V, F);
             c.faces = num_faces(mesh);
             py::gil_scoped_release release;
             c.mesh = ContactMesh<double>(mesh, c.X_TM);
             return c;
           }),
           py::arg("V"), py::arg("F"), py::arg("X_TM") = py::none(),
           "Prepares (V, F) given in frame M; X_TM (4x4, mm) places it in the tool frame (default: identity, the mesh is "
           "already in the tool frame, e.g. the tooth frame of a plan: pass inv(plan.X_ST)).")
      .def_property_readonly("num_faces", [](const PyContactMesh& c) { return c.faces; })
      .def_property_readonly("X_TM", [](const PyContactMesh& c) { return mat4(c.X_TM); });

  m.def(
      "drop_cutter",
      [](const PyCutter& cutter, const PyContactMesh& mesh, const DArray& xy, int threads) {
        const auto pts = xy_of(xy, "xy");
        const int t = threads_of(threads);
        std::vector<std::optional<Contact<double>>> r;
        {
          py::gil_scoped_release release;
          r = visit_cutter(cutter.spec, [&](const auto& c) {
            return drop_cutter_batch(c, mesh.mesh, std::span<const Vec2<double>>(pts), t);
          });
        }
        py::dict d = contacts_dict(r);
        Eigen::VectorXd z(static_cast<Eigen::Index>(r.size()));
        for (std::size_t i = 0; i < r.size(); ++i) z(static_cast<Eigen::Index>(i)) = r[i] ? r[i]->cl.z() : std::numeric_limits<double>::quiet_NaN();
        d["z"] = to_numpy(std::move(z));
        return d;
      },
      py::arg("cutter"), py::arg("mesh"), py::arg("xy"), py::kw_only(), py::arg("threads") = 1,
      "Batch drop-cutter in the tool frame: for each row (x, y) of `xy` (n, 2), the highest tip height at which the "
      "cutter lowered along -z touches the mesh. Returns a dict of numpy arrays: z (n,) (NaN: nothing under the "
      "cutter), hit (n,) bool, cl and cc (n, 3) (cutter location = tip centre, contact point), type (n,) int8 (-1 none, "
      "0 facet, 1 edge, 2 vertex), face (n,) int32 and lambda (n,) (0). `threads`: 0 = all hardware threads, 1 = the "
      "calling thread; results do not depend on it.");
  m.def(
      "push_cutter",
      [](const PyCutter& cutter, const PyContactMesh& mesh, const DArray& p1, const DArray& p2, const DArray& z0, int threads) {
        const auto a = xy_of(p1, "p1"), b = xy_of(p2, "p2");
        if (a.size() != b.size()) throw py::value_error("p1 and p2 must have the same number of rows");
        if (z0.ndim() > 1 || (z0.size() != 1 && static_cast<std::size_t>(z0.size()) != a.size()))
          throw py::value_error("z0 must be a number or have one value per row of p1");
        std::vector<PushQuery<double>> q(a.size());
        for (std::size_t i = 0; i < q.size(); ++i) q[i] = PushQuery<double>{a[i], b[i], z0.size() == 1 ? z0.data()[0] : z0.data()[i]};
        const int t = threads_of(threads);
        std::vector<std::optional<Contact<double>>> r;
        {
          py::gil_scoped_release release;
          r = visit_cutter(cutter.spec, [&](const auto& c) {
            return push_cutter_batch(c, mesh.mesh, std::span<const PushQuery<double>>(q), t);
          });
        }
        return contacts_dict(r);
      },
      py::arg("cutter"), py::arg("mesh"), py::arg("p1"), py::arg("p2"), py::arg("z0"), py::kw_only(), py::arg("threads") = 1,
      "Batch push-cutter in the tool frame: the cutter, tip at height z0, moved horizontally from p1 to p2 (rows of "
      "(n, 2) arrays; z0 a number or (n,)), stops at its first contact. Returns a dict of numpy arrays: hit (n,) bool, "
      "lambda (n,) path parameter in [0, 1] of the contact (NaN: the path is free), cl and cc (n, 3), type (n,) int8 "
      "(-1 none, 0 facet, 1 edge, 2 vertex) and face (n,) int32. `threads`: 0 = all hardware threads, 1 = the calling "
      "thread; results do not depend on it.");
}

}  // namespace toothprep::python
