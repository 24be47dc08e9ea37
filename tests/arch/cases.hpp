#pragma once
// The cases the arch sweep runs: the two bundled real arches (tests/data/real/sjtu-case0-arch), split
// into FDI-numbered crowns by `label_dental_arch`, and phantom teeth (whole teeth with roots, or crowns
// with their true design), plus the sweep's planning density.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "arch/sweep.hpp"
#include "toothprep/io/read_mesh.hpp"
#include "toothprep/phantom/make_phantom.hpp"

namespace toothprep::sweep {

/// Both labelled arches, read once per process from `data_dir` (the tests' data folder).
struct RealArches {
  DentalArch<double> upper, lower;
  const DentalArch<double>& of(int fdi) const { return fdi_jaw(fdi) == Jaw::upper ? upper : lower; }
};

inline const RealArches& real_arches(const std::string& data_dir) {
  static std::map<std::string, std::unique_ptr<RealArches>> cache;
  auto& slot = cache[data_dir];
  if (!slot) {
    slot = std::make_unique<RealArches>();
    const std::string dir = data_dir + "/real/sjtu-case0-arch/";
    slot->upper = label_dental_arch<double>(read_mesh(dir + "Ref_Upper_Mesh_Tag=0.obj"), Jaw::upper);
    slot->lower = label_dental_arch<double>(read_mesh(dir + "Ref_Lower_Mesh_Tag=0.obj"), Jaw::lower);
  }
  return *slot;
}

/// The FDI numbers of the bundled arches (each jaw holds teeth 1–7 of both quadrants).
inline std::vector<int> real_arch_fdis() {
  std::vector<int> v;
  for (int q : {1, 2, 3, 4})
    for (int p = 1; p <= 7; ++p) v.push_back(10 * q + p);
  return v;
}

/// One tooth of a real arch: its crown, its arch neighbours (mesial, distal), the rest of the arch.
inline SweepCase real_case(const RealArches& arches, int fdi) {
  const DentalArch<double>& arch = arches.of(fdi);
  const ArchTooth<double>& t = arch.at(fdi);
  SweepCase c;
  c.name = std::to_string(fdi);
  c.fdi = fdi;
  c.kind = t.kind;
  c.unprepared_S = t.mesh_S;
  for (const auto* n : arch.neighbours(fdi)) c.neighbours_S.push_back(n->mesh_S);
  c.rest_S = arch.others(fdi);
  c.arch = &arch;
  return c;
}

/// A phantom case as a sweep case: the unprepared tooth (crown or whole tooth), its neighbours, the
/// rest of the scan (neighbours, gingiva, cheek) and the true outward direction; with `truth_design`
/// the generator's prepared tooth is the design, else the designer designs one.
inline SweepCase phantom_case(const phantom::PhantomCase& pc, std::string name, bool truth_design) {
  SweepCase c;
  c.name = std::move(name);
  c.kind = pc.options.kind;
  c.unprepared_S = pc.unprepared;
  c.neighbours_S = pc.neighbours;
  for (const auto& n : pc.neighbours) c.rest_S = c.rest_S.F.rows() ? concatenate(c.rest_S, n) : n;
  if (pc.gingiva) c.rest_S = c.rest_S.F.rows() ? concatenate(c.rest_S, *pc.gingiva) : *pc.gingiva;
  if (pc.cheek) c.rest_S = c.rest_S.F.rows() ? concatenate(c.rest_S, *pc.cheek) : *pc.cheek;
  c.outward_S = pc.outward_S;
  if (truth_design) c.design_S = pc.prepared;
  return c;
}

/// The whole teeth of the sweep: every kind with roots, as many as the kind may have.
struct WholeTooth {
  ToothKind kind;
  int roots;
};
inline std::vector<WholeTooth> whole_teeth() {
  return {{ToothKind::molar, 2}, {ToothKind::molar, 3}, {ToothKind::premolar, 1},
          {ToothKind::premolar, 2}, {ToothKind::canine, 1}, {ToothKind::incisor, 1}};
}

inline std::string whole_tooth_name(const WholeTooth& w) {
  return "phantom " + std::string(to_string(w.kind)) + ", " + std::to_string(w.roots) + (w.roots == 1 ? " root" : " roots");
}

inline phantom::PhantomCase make_whole_tooth(const WholeTooth& w, std::uint64_t seed = 1) {
  phantom::PhantomOptions o;
  o.kind = w.kind;
  o.seed = seed;
  o.root_count = w.roots;
  o.resolution_mm = 0.15;
  return phantom::make_phantom(o);
}

/// A phantom crown with its true design (the generator's prepared tooth).
struct CrownPhantom {
  std::string name;
  phantom::PhantomOptions options;
};

/// Every kind at tilt 0, 12 and 25° (mesiodistal tipping against the neighbours), with neighbours and
/// gingiva, at 0.15 mm resolution.
inline std::vector<CrownPhantom> crown_phantoms() {
  std::vector<CrownPhantom> v;
  for (ToothKind k : {ToothKind::molar, ToothKind::premolar, ToothKind::canine, ToothKind::incisor})
    for (double tilt : {0.0, 12.0, 25.0}) {
      CrownPhantom p;
      p.name = "phantom " + std::string(to_string(k)) + ", tilt " + std::to_string(int(tilt)) + "°";
      p.options.kind = k;
      p.options.tilt_deg = tilt;
      p.options.resolution_mm = 0.15;
      v.push_back(std::move(p));
    }
  return v;
}

/// One draw of the randomised phantom campaign (`scripts/campaign N`): the kind cycles through all
/// four; tilt uniform in [0, 25]°, tilt axis uniform; interproximal gap uniform in [0.05, 1] mm; cheek
/// in every other case; vertex noise 0, 0.01 or 0.03 mm on the scan's teeth (not on the design);
/// resolution 0.3 (coarse) or 0.15 mm (fine); one case in three designed from the unprepared tooth
/// (with roots when the kind allows), the others planned on the true design.
struct CampaignDraw {
  std::string name;
  phantom::PhantomOptions options;
  double noise_mm = 0;
  bool truth_design = true;
};

inline CampaignDraw campaign_draw(std::uint64_t seed, int k) {
  phantom::detail::Rng rng(phantom::detail::mix_seed(seed * 1000003u + std::uint64_t(k)));
  const ToothKind kinds[] = {ToothKind::molar, ToothKind::premolar, ToothKind::canine, ToothKind::incisor};
  CampaignDraw d;
  auto& o = d.options;
  o.kind = kinds[k % 4];
  o.seed = seed * 7919u + std::uint64_t(k);
  o.tilt_deg = rng.uniform(0, 25);
  o.tilt_axis_deg = rng.uniform(0, 360);
  o.interproximal_gap_mm = rng.uniform(0.05, 1.0);
  o.cheek = k % 2 == 1;
  const double noise[] = {0.0, 0.01, 0.03};
  d.noise_mm = noise[static_cast<int>(rng.uniform(0, 3)) % 3];
  o.resolution_mm = rng.unit() < 0.5 ? 0.3 : 0.15;
  d.truth_design = k % 3 != 2;
  if (!d.truth_design) o.root_count = o.kind == ToothKind::molar ? 2 : 1;
  char b[200];
  std::snprintf(b, sizeof b, "#%d %s tilt %.1f° gap %.2f mm%s noise %.2f res %.2f %s", k, std::string(to_string(o.kind)).c_str(), o.tilt_deg,
                o.interproximal_gap_mm, o.cheek ? " cheek" : "", d.noise_mm, o.resolution_mm, d.truth_design ? "true design" : "designed");
  d.name = b;
  return d;
}

/// Seeded vertex noise (uniform in ±noise per coordinate) on a mesh.
inline void add_noise(TriMesh<double>& m, double noise_mm, std::uint64_t seed) {
  if (!(noise_mm > 0)) return;
  phantom::detail::Rng rng(phantom::detail::mix_seed(seed));
  for (Eigen::Index i = 0; i < m.V.rows(); ++i)
    for (int j = 0; j < 3; ++j) m.V(i, j) += rng.uniform(-noise_mm, noise_mm);
}

/// The campaign's case: the phantom, its scan's teeth (unprepared tooth and neighbours) noisy.
inline SweepCase campaign_case(const CampaignDraw& d) {
  phantom::PhantomCase pc = phantom::make_phantom(d.options);
  add_noise(pc.unprepared, d.noise_mm, d.options.seed + 1);
  for (std::size_t i = 0; i < pc.neighbours.size(); ++i) add_noise(pc.neighbours[i], d.noise_mm, d.options.seed + 2 + i);
  return phantom_case(pc, d.name, d.truth_design);
}

/// The sweep's options: the CLI's planning and design defaults, the simulation at 0.05 mm dexels.
inline SweepOptions sweep_options() {
  SweepOptions o;
  o.simulation_resolution_mm = 0.05;
  o.deviation_samples = 10000;
  return o;
}

}  // namespace toothprep::sweep
