// Multiblade coordinate transform (Coleman; Johnson, "Helicopter Theory", sec. 8.4; Bir, NREL
// TP-500-42553) of the system linearised about the current state. For each rotor with N blades,
// blade k (0-based) at azimuth psi_k = Omega t + 2 pi k / N, and each blade DOF label shared by
// the blades, the N blade DOFs q^(k) become
//     q^(k) = q_0 + sum_{n=1}^{(N-1)/2} (q_nc cos n psi_k + q_ns sin n psi_k) + q_d (-1)^k (N even),
// q = T(t) z (fuselage DOFs unchanged). Substituting in M q'' + C q' + K q = f and projecting the
// blade equations with T^{-1}:
//     M_F = T^-1 M T,  C_F = T^-1 (C T + 2 M T'),  K_F = T^-1 (K T + C T' + M T'').
// For an isotropic rotor in axial flow these are constant; otherwise the analysis averages them
// over `azimuths` equally spaced azimuths of one revolution (the constant-coefficient
// approximation) and reports how much they vary. Modes of the fixed-frame system are labelled
// the 2GCHAS way: <blade mode>C (collective), D (differential), P / R (progressive / regressive
// whirl of cyclic harmonic n, with the harmonic number when N >= 5: P1, P2, R1, R2).
#include <fmt/format.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <rotorkit/analysis.hpp>
#include <rotorkit/numerics/modes.hpp>
#include <rotorkit/plugin.hpp>

namespace {

using cd = std::complex<double>;
constexpr double pi = std::numbers::pi;

// One multiblade coordinate (or an unchanged fuselage DOF).
struct Coordinate {
  std::string name, rotor, base;  // base: the blade-mode name ("L1") or the local label
  int dof = -1;                   // fuselage: its position among the reduced DOFs
  int group = -1;                 // blade coordinates: index into groups
  int harmonic = 0;               // 0 collective, n cyclic, N/2 differential
  char kind = 'f';                // f fuselage, c collective, x cosine, y sine, d differential
};

// The N DOFs of one blade label of one rotor.
struct Group {
  std::string rotor, local, base;
  bool mapped = false;
  int blades = 0;
  double omega = 0.0;
  std::vector<int> dofs;  // by blade
  int first_coordinate = 0;
  int cyclic_harmonics = 0;
};

class Mbc final : public rk::Analysis {
 public:
  static rk::ParamList params() {
    return {
        rk::texts("blade_labels",
                  "names of the blade DOFs' modes for the labels, as \"local=name\" (e.g. \"lag_hinge.q=L1\", "
                  "\"flap_hinge.q=F1\"; F flap, L lag, T torsion, number = mode order); unnamed DOFs use their label")
            .def(std::vector<std::string>{}),
        rk::integer("azimuths", "1", "azimuths of one revolution at which the transformed matrices are evaluated and averaged")
            .min(1)
            .def(1L),
        rk::integer("modes", "1", "number of modes written (lowest frequencies first)").min(1).def(50L),
        rk::flag("write_matrices", "write the fixed-frame K, C, M and the transform T").def(true),
        rk::text("format", "file format of the matrices").one_of({"matrix_market", "csv"}).def(std::string("matrix_market")),
        rk::text("prefix", "prefix of the files written").def(std::string("mbc_")),
    };
  }

  Mbc(const rk::Params& p, const rk::BuildContext&) : p_(p) {
    for (const auto& s : p.texts("blade_labels")) {
      const auto eq = s.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == s.size())
        throw rk::Error(fmt::format("blade_labels entry '{}' is not of the form \"local=name\" (e.g. \"lag_hinge.q=L1\")", s));
      names_[s.substr(0, eq)] = s.substr(eq + 1);
    }
  }

  void run(rk::AnalysisContext& ctx) override {
    const rk::System& sys = ctx.system();
    rk::SystemState s = ctx.state();
    if (s.q.size() != sys.size()) s.resize(sys.size());
    const double t0 = s.time;
    const long samples = p_.integer("azimuths");
    if (sys.rotors().empty() || sys.blade_dofs().empty())
      throw rk::Error("the model has no rotor with blade DOFs: the multiblade transform needs a rotor subsystem");
    // The period of the averaging: one revolution of the first blade DOF's rotor (as the groups).
    double omega = 0.0;
    for (const auto& r : sys.rotors())
      if (r.name == sys.blade_dofs().front().rotor) omega = std::abs(r.omega);
    if (omega == 0.0)
      throw rk::Error(
          fmt::format("rotor '{}' has zero speed: the multiblade transform needs a turning rotor", sys.blade_dofs().front().rotor));
    const double period = 2 * pi / omega;
    // Algebraic DOFs (the multipliers of a hub-mast coupling, massless nodes) are condensed at
    // each azimuth on one partitioned basis (rk::linear::condense_in_time): the blade DOFs and the
    // non-rotating ones stay coordinates, a rotating hub tied to a mast is eliminated, and the
    // basis' rates (the hub turning) enter the reduced C and K exactly.
    const std::vector<int> keep = rk::linear::coordinate_priority(sys);
    rk::linear::Condensation::Partition partition;
    auto jacobians_at = [&](double time) {
      s.time = time;
      Eigen::VectorXd R;
      rk::SystemJacobians J;
      sys.jacobians(s, R, J);
      return rk::linear::DenseJacobians{Eigen::MatrixXd(J.K), Eigen::MatrixXd(J.C), Eigen::MatrixXd(J.M)};
    };
    const double h = 5e-3 / omega;  // h w = 5e-3: see condense_in_time (truncation ~1e-11, round-off ~2e-11)
    std::vector<rk::linear::CondensedMatrices> reduced;
    for (long j = 0; j < samples; ++j)
      reduced.push_back(rk::linear::condense_in_time(jacobians_at, t0 + period * static_cast<double>(j) / static_cast<double>(samples), h,
                                                     true, sys.dof_labels(), keep, partition));
    build(sys, reduced.front().condensation.independent());
    const int n = static_cast<int>(coords_.size());
    Eigen::MatrixXd KF = Eigen::MatrixXd::Zero(n, n), CF = KF, MF = KF, T0;
    std::vector<std::array<Eigen::MatrixXd, 3>> all;
    for (long j = 0; j < samples; ++j) {
      s.time = t0 + period * static_cast<double>(j) / static_cast<double>(samples);
      Eigen::MatrixXd T, Td, Tdd;
      transform(s.time, T, Td, Tdd);
      if (j == 0) T0 = T;
      const Eigen::PartialPivLU<Eigen::MatrixXd> lu(T);
      const Eigen::MatrixXd &K = reduced[j].K, &C = reduced[j].C, &M = reduced[j].M;
      std::array<Eigen::MatrixXd, 3> F = {lu.solve(K * T + C * Td + M * Tdd), lu.solve(C * T + 2 * M * Td), lu.solve(M * T)};
      KF += F[0] / samples, CF += F[1] / samples, MF += F[2] / samples;
      all.push_back(std::move(F));
    }
    double variation = 0.0;
    for (const auto& F : all) {
      const Eigen::MatrixXd* avg[3] = {&KF, &CF, &MF};
      for (int m = 0; m < 3; ++m) {
        const double scale = std::max(avg[m]->cwiseAbs().maxCoeff(), 1e-300);
        variation = std::max(variation, (F[m] - *avg[m]).cwiseAbs().maxCoeff() / scale);
      }
    }
    std::vector<std::string> names;
    for (const auto& c : coords_) names.push_back(c.name);
    const auto ss = rk::linear::state_space(KF, CF, MF, names);
    std::vector<rk::linear::Mode> modes = rk::linear::state_space_modes(ss.A, n);
    if (static_cast<long>(modes.size()) > p_.integer("modes")) modes.resize(p_.integer("modes"));
    separate_repeated(modes);
    for (auto& m : modes) m.label = label(m);

    const std::string pre = p_.text("prefix");
    ctx.output().write_table(rk::linear::modes_table(pre, modes, names));
    rk::Table shapes{pre + "mode_shapes", {"mode", "node", "dof", "real", "imag"}, {}};
    for (std::size_t k = 0; k < modes.size(); ++k)
      for (int i = 0; i < n; ++i)
        shapes.add({static_cast<long>(k + 1), coords_[i].kind == 'f' ? std::string("fixed") : coords_[i].rotor, coords_[i].name,
                    modes[k].shape[i].real(), modes[k].shape[i].imag()});
    ctx.output().write_table(shapes);
    rk::Table ct{pre + "coordinates", {"index", "name", "rotor", "blade_dof", "kind", "harmonic"}, {}};
    static const std::map<char, std::string> kinds = {
        {'f', "fixed"}, {'c', "collective"}, {'x', "cosine"}, {'y', "sine"}, {'d', "differential"}};
    for (std::size_t i = 0; i < coords_.size(); ++i) {
      const auto& c = coords_[i];
      ct.add({static_cast<long>(i + 1), c.name, c.rotor, c.kind == 'f' ? zlabels_[c.dof] : groups_[c.group].local, kinds.at(c.kind),
              static_cast<long>(c.harmonic)});
    }
    ctx.output().write_table(ct);
    ctx.output().write_table(rk::Table{pre + "summary", {"azimuths", "coefficient_variation"}, {{samples, variation}}});
    if (p_.flag("write_matrices")) {
      const std::string f = p_.text("format");
      rk::linear::write_matrix(ctx.output(), pre + "K", KF, f, names, "fixed-frame stiffness (multiblade coordinates)");
      rk::linear::write_matrix(ctx.output(), pre + "C", CF, f, names, "fixed-frame damping (multiblade coordinates)");
      rk::linear::write_matrix(ctx.output(), pre + "M", MF, f, names, "fixed-frame mass (multiblade coordinates)");
      rk::linear::write_matrix(ctx.output(), pre + "T", T0, f, names, "q = T z at the state time (rows: DOFs, columns: coordinates)");
    }
    ctx.progress(
        fmt::format("mbc: {} rotor(s), {} coordinates, coefficient variation over {} azimuth(s) {:.2g}", rotors_, n, samples, variation));
    if (samples > 1 && variation > 1e-8)
      ctx.progress(
          fmt::format("mbc: the fixed-frame coefficients vary by {:.3g} (relative) around the azimuth: the modes are those of "
                      "their average (use floquet for the periodic system)",
                      variation));
  }

 private:
  // Coordinates on the reduced DOFs `ind` (independent DOF indices, increasing: all of them when
  // nothing is condensed); the rows of the transform are positions in `ind`.
  void build(const rk::System& sys, const std::vector<int>& ind) {
    std::vector<int> pos(sys.size(), -1);
    zlabels_.clear();
    for (std::size_t k = 0; k < ind.size(); ++k) pos[ind[k]] = static_cast<int>(k), zlabels_.push_back(sys.dof_labels()[ind[k]]);
    const auto rotors = sys.rotors();
    const auto blades = sys.blade_dofs();
    if (rotors.empty() || blades.empty())
      throw rk::Error("the model has no rotor with blade DOFs: the multiblade transform needs a rotor subsystem");
    rotors_ = static_cast<int>(rotors.size());
    std::map<std::string, const rk::RotorInfo*> by_name;
    for (const auto& r : rotors) {
      if (r.blade_count < 1) throw rk::Error(fmt::format("rotor '{}' has {} blades", r.name, r.blade_count));
      if (r.omega == 0.0) throw rk::Error(fmt::format("rotor '{}' has zero speed: the multiblade transform needs a turning rotor", r.name));
      by_name[r.name] = &r;
    }
    std::vector<char> is_blade(ind.size(), 0);
    groups_.clear();
    std::map<std::pair<std::string, std::string>, int> gi;
    for (const auto& b : blades) {
      auto rit = by_name.find(b.rotor);
      if (rit == by_name.end())
        throw rk::Error(fmt::format("blade DOF {} names rotor '{}', which the model does not have", b.index, b.rotor));
      const rk::RotorInfo& r = *rit->second;
      if (b.blade < 0 || b.blade >= r.blade_count)
        throw rk::Error(fmt::format("blade DOF '{}' of rotor '{}' is on blade {} of {}", b.local, r.name, b.blade + 1, r.blade_count));
      auto key = std::make_pair(b.rotor, b.local);
      auto [it, fresh] = gi.try_emplace(key, static_cast<int>(groups_.size()));
      if (fresh) {
        Group g;
        g.rotor = r.name, g.local = b.local, g.blades = r.blade_count, g.omega = std::abs(r.omega);
        g.dofs.assign(r.blade_count, -1);
        auto nm = names_.find(b.local);
        g.mapped = nm != names_.end();
        g.base = g.mapped ? nm->second : b.local;
        g.cyclic_harmonics = (r.blade_count - 1) / 2;
        groups_.push_back(g);
      }
      Group& g = groups_[it->second];
      if (g.dofs[b.blade] >= 0)
        throw rk::Error(fmt::format("rotor '{}' blade {} has two DOFs labelled '{}'", r.name, b.blade + 1, b.local));
      if (pos.at(b.index) < 0)
        throw rk::SolverError(
            fmt::format("blade DOF {} of rotor '{}' is eliminated by the model's constraint multipliers: the multiblade "
                        "transform needs it as a coordinate",
                        sys.dof_labels()[b.index], r.name));
      g.dofs[b.blade] = pos[b.index];
      is_blade.at(pos[b.index]) = 1;
    }
    for (const auto& g : groups_)
      for (int k = 0; k < g.blades; ++k)
        if (g.dofs[k] < 0)
          throw rk::Error(fmt::format("rotor '{}' blade {} has no DOF labelled '{}' that the other blades have", g.rotor, k + 1, g.local));
    coords_.clear();
    for (int i = 0; i < static_cast<int>(ind.size()); ++i)
      if (!is_blade[i]) coords_.push_back({zlabels_[i], "", zlabels_[i], i, -1, 0, 'f'});
    const bool many = rotors.size() > 1;
    for (std::size_t gidx = 0; gidx < groups_.size(); ++gidx) {
      Group& g = groups_[gidx];
      g.first_coordinate = static_cast<int>(coords_.size());
      const std::string stem = (many ? g.rotor + ":" : "") + g.base + (g.mapped ? "" : ".");
      const int G = static_cast<int>(gidx);
      coords_.push_back({stem + "C", g.rotor, g.base, -1, G, 0, 'c'});
      for (int h = 1; h <= g.cyclic_harmonics; ++h) {
        coords_.push_back({fmt::format("{}{}{}c", stem, g.mapped ? "_" : "", h), g.rotor, g.base, -1, G, h, 'x'});
        coords_.push_back({fmt::format("{}{}{}s", stem, g.mapped ? "_" : "", h), g.rotor, g.base, -1, G, h, 'y'});
      }
      if (g.blades % 2 == 0) coords_.push_back({stem + "D", g.rotor, g.base, -1, G, g.blades / 2, 'd'});
    }
  }

  // q = T z and its time derivatives at time t.
  void transform(double t, Eigen::MatrixXd& T, Eigen::MatrixXd& Td, Eigen::MatrixXd& Tdd) const {
    const int n = static_cast<int>(coords_.size());
    T.setZero(n, n), Td.setZero(n, n), Tdd.setZero(n, n);
    for (int c = 0; c < n; ++c) {
      const Coordinate& co = coords_[c];
      if (co.kind == 'f') {
        T(co.dof, c) = 1.0;
        continue;
      }
      const Group& g = groups_[co.group];
      for (int k = 0; k < g.blades; ++k) {
        const int row = g.dofs[k];
        const double w = g.omega, h = co.harmonic, psi = w * t + 2 * pi * k / g.blades;
        switch (co.kind) {
          case 'c':
            T(row, c) = 1.0;
            break;
          case 'd':
            T(row, c) = k % 2 == 0 ? 1.0 : -1.0;
            break;
          case 'x':
            T(row, c) = std::cos(h * psi), Td(row, c) = -h * w * std::sin(h * psi), Tdd(row, c) = -h * h * w * w * std::cos(h * psi);
            break;
          default:
            T(row, c) = std::sin(h * psi), Td(row, c) = h * w * std::cos(h * psi), Tdd(row, c) = -h * h * w * w * std::sin(h * psi);
        }
      }
    }
  }

  // Repeated eigenvalues (collective and differential of an isotropic rotor, for one) leave the
  // eigenvectors any mix of their subspace: choose the basis that is 1 on one of the subspace's
  // pivot coordinates and 0 on the others, so that each vector has one dominant coordinate.
  static void separate_repeated(std::vector<rk::linear::Mode>& modes) {
    std::vector<char> done(modes.size(), 0);
    for (std::size_t i = 0; i < modes.size(); ++i) {
      if (done[i]) continue;
      std::vector<std::size_t> group{i};
      for (std::size_t j = i + 1; j < modes.size(); ++j)
        if (std::abs(modes[j].lambda - modes[i].lambda) <= 1e-8 * std::max(std::abs(modes[i].lambda), 1e-300)) group.push_back(j);
      for (auto g : group) done[g] = 1;
      if (group.size() < 2) continue;
      const Eigen::Index n = modes[i].shape.size(), d = static_cast<Eigen::Index>(group.size());
      Eigen::MatrixXcd S(n, d);
      for (Eigen::Index c = 0; c < d; ++c) S.col(c) = modes[group[c]].shape;
      Eigen::ColPivHouseholderQR<Eigen::MatrixXcd> qr(S.transpose());
      if (qr.rank() < d) continue;
      Eigen::MatrixXcd P(d, d);
      for (Eigen::Index r = 0; r < d; ++r) P.row(r) = S.row(qr.colsPermutation().indices()[r]);
      const Eigen::MatrixXcd Snew = S * P.inverse();
      for (Eigen::Index c = 0; c < d; ++c) {
        modes[group[c]].shape = Snew.col(c);
        rk::linear::normalise(modes[group[c]].shape);
      }
    }
  }

  // 2GCHAS-style label of a fixed-frame mode from its dominant coordinate.
  std::string label(const rk::linear::Mode& m) const {
    const int k = rk::linear::dominant(m.shape);
    const Coordinate& c = coords_[k];
    if (c.kind == 'f') return c.name;
    const Group& g = groups_[c.group];
    const std::string stem = (rotors_ > 1 ? g.rotor + ":" : "") + g.base + (g.mapped ? "" : ".");
    if (c.kind == 'c') return stem + "C";
    if (c.kind == 'd') return stem + "D";
    // Cyclic pair (a, b) = (q_nc, q_ns): forward whirl |a + i b|, backward |a - i b| (psi grows
    // in the direction of rotation). Progressive: omega_F = omega_R + n Omega, omega_R >= 0, i.e.
    // forward whirl with omega_F - n Omega >= 0; regressive otherwise (a soft in-plane regressive
    // lag mode whirls forward at n Omega - omega_R).
    const int base = c.kind == 'x' ? k : k - 1;
    const cd a = m.shape[base], b = m.shape[base + 1];
    const double forward = std::abs(a + cd(0, 1) * b), backward = std::abs(a - cd(0, 1) * b);
    const bool progressive = forward >= backward && m.lambda.imag() - c.harmonic * g.omega >= 0;
    const std::string index = g.cyclic_harmonics > 1 ? std::to_string(c.harmonic) : "";
    return stem + (progressive ? "P" : "R") + index;
  }

  rk::Params p_;
  std::map<std::string, std::string> names_;
  std::vector<Group> groups_;
  std::vector<Coordinate> coords_;
  std::vector<std::string> zlabels_;  // labels of the reduced DOFs (coordinates before the transform)
  int rotors_ = 0;
};

}  // namespace

ROTORKIT_PLUGIN("mbc", "1.0.0") {
  registry.add<rk::Analysis, Mbc>(
      {"mbc", "multiblade coordinate transform of the linearised system and its fixed-frame modes (2GCHAS labels)", Mbc::params()});
}
