// Aerodynamic loads of a supercomponent in the structural residual.
//
// Every aerosegment's ACP moves with its structural link (aero_model.hpp): the section
// kinematics come from the linked nodes' DOFs (elastic deformation, rotations and their rates),
// the frame's motion, and the induced velocity of the rotor's inflow model. The airloads model
// gives lift, drag, radial force and the quarter-chord moment per span; times the segment width
// they act at the elastic axis as
//     F = L e_L + D e_D + F_r B e_x,   M = M_qc lead B e_x + (qc_offset c_hat) x F,
// with e_D along the air's velocity relative to the section (in its normal plane) and e_L normal
// to it (e_L = B e_z at zero inflow angle). They enter the residual by virtual work through the
// same link that gives the kinematics: the elastic-axis velocity is linear in the node rates,
//     v = (1 - eta) v_a + eta v_b + omega x (R offset + d),  omega = (1 - eta) T(phi_a) phi_a' + eta T(phi_b) phi_b',
// so the generalised forces are Q_ta = (1 - eta) F, Q_ra = (1 - eta) T(phi_a)^T (M + arm x F) (and
// likewise for node b), and R -= s Q (s: the load scale).
//
// A stateful airloads model's states are first-order DOFs of their segment:
//     S (x' - f(x, section input)) = 0,  S = rho V_ref c^2 dr / 4  (force x time, a row scale only).
// A rotor's inflow model is driven by the rotor's load coefficients, summed over its ACPs in the
// convention of inflow.hpp (r and psi of the undeformed ACP):
//     CT = sum F_z / (rho pi R^2 (Omega R)^2),  cl = sum F_z r sin psi / (rho pi R^3 (Omega R)^2),
//     cm = -sum F_z r cos psi / (rho pi R^3 (Omega R)^2).
// - A model with states: they are first-order DOFs, (rho pi R^2 (Omega R)^2 / Omega)(x' - f(x, CT, cl, cm)) = 0.
// - A model without states and time_constant tau > 0: the coefficients c that drive it lag the
//   loads, rho pi R^2 (Omega R)^2 (tau c' + c - CT(q, q', c)) = 0 (and the moment rows with R).
// - Without states and tau = 0: c = CT(q, q', c) is solved at every evaluation (a bracketed solve
//   of the thrust, then Newton on all three), and the tangents carry dc/dq by the implicit
//   function theorem: dc/dq = (I - dCT/dc)^{-1} dCT/dq.
// The induced velocity at an ACP is -lambda(r/R, psi) Omega R along the shaft.
//
// Tangents: central differences local to each segment (its link DOFs, their rates and
// accelerations, its airloads states and the inflow variables), steps 1e-6 of the variable's
// size or of its reference scale (length: the radius or span, speed: Omega R or the flight
// speed, 1 rad, and 1e-3 for inflow variables): truncation ~1e-12 relative. The inflow rows'
// derivatives chain the segments' load derivatives through the model's (exact state Jacobian when
// the model gives one, else central differences).
#include "aero_coupling.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "rotorkit/airloads.hpp"
#include "rotorkit/error.hpp"

namespace rk {

namespace {
constexpr double pi = std::numbers::pi;
constexpr double fd_step = 1e-6;
}  // namespace

AeroCoupling::AeroCoupling(const Supercomponent& sc, const std::vector<NodeInfo>& nodes, std::function<FrameMotion(double)> frame_at)
    : sc_(sc), frame_at_(std::move(frame_at)) {
  if (!sc.airloads_model) throw Error(fmt::format("supercomponent '{}' has no airloads model", sc.name));
  rotor_ = sc.kind == AeroKind::rotor;
  const int na = sc.airloads_model->state_count();
  rates_ = na > 0;
  auto local = [&](int node) {
    const std::string& name = nodes.at(static_cast<std::size_t>(node)).name;
    for (std::size_t i = 0; i < node_names_.size(); ++i)
      if (node_names_[i] == name) return static_cast<int>(i);
    node_names_.push_back(name);
    positions_.push_back(nodes[static_cast<std::size_t>(node)].position);
    return static_cast<int>(node_names_.size()) - 1;
  };
  if (rotor_) {
    if (!(sc.omega > 0.0) || !(sc.radius > 0.0))
      throw Error(fmt::format("rotor '{}' needs a positive speed and radius for its airloads (omega = {} rad/s, radius = {} m)", sc.name,
                              sc.omega, sc.radius));
    length_ = sc.radius, speed_ = sc.omega * sc.radius;
    force_scale_ = sc.air_density * pi * sc.radius * sc.radius * speed_ * speed_;
    moment_scale_ = force_scale_ * sc.radius;
    if (sc.inflow_model) {
      inflow_states_ = sc.inflow_model->state_count();
      consistent_ = inflow_states_ == 0 && sc.inflow_time_constant == 0.0;
      inflow_dofs_ = inflow_states_ > 0 ? inflow_states_ : consistent_ ? 0 : 3;
    }
  } else {
    double span = 0.0;
    for (const auto& c : sc.components)
      for (const auto& s : c.segments) span = std::max({span, std::abs(s.r_start), std::abs(s.r_end)});
    length_ = std::max(span, 1e-3);
    // The flight speed (at least 1 m/s) scales the rate steps of the tangents.
    speed_ = std::max(1.0, frame_at_(0.0).origin_velocity.norm());
  }
  int states = 0;
  for (std::size_t c = 0; c < sc.components.size(); ++c)
    for (const auto& s : sc.components[c].segments) {
      Segment g;
      g.component = static_cast<int>(c), g.index = s.index;
      g.a = local(s.acp.link.a), g.b = local(s.acp.link.b);
      g.states = states;
      const double v = rotor_ ? std::max(sc.omega * std::abs(s.acp.r), 0.05 * speed_) : speed_;
      g.state_scale = sc.air_density * v * s.acp.chord * s.acp.chord * s.width() / 4.0;
      states += na;
      segments_.push_back(g);
    }
  airload_states_ = states;
}

std::vector<std::string> AeroCoupling::internal_labels() const {
  std::vector<std::string> out;
  if (inflow_states_ > 0)
    for (int i = 0; i < inflow_states_; ++i) out.push_back(fmt::format("inflow{}", i));
  else if (inflow_dofs_ == 3)
    out = {"inflow_ct", "inflow_cl", "inflow_cm"};
  const auto names = sc_.airloads_model->state_names();
  const int na = sc_.airloads_model->state_count();
  for (const auto& g : segments_)
    for (int i = 0; i < na; ++i)
      out.push_back(fmt::format("{}.s{}.{}", sc_.components[static_cast<std::size_t>(g.component)].name, g.index + 1,
                                i < static_cast<int>(names.size()) ? names[static_cast<std::size_t>(i)] : fmt::format("x{}", i)));
  return out;
}

AeroCoupling::Inflow AeroCoupling::inflow_at(const FrameMotion& f, const double* dofs) const {
  Inflow in;
  if (!rotor_ || !sc_.inflow_model) return in;
  const Eigen::Vector3d u = -f.origin_velocity;  // the air relative to the hub, frame axes (still air)
  in.condition.omega = sc_.omega, in.condition.radius = sc_.radius, in.condition.density = sc_.air_density;
  in.condition.mu = std::hypot(u.x(), u.y()) / speed_;
  in.condition.mu_z = -u.z() / speed_;
  if (inflow_states_ > 0) {
    in.states = dofs, in.count = inflow_states_;
  } else if (!consistent_) {
    in.drive = {dofs[0], dofs[1], dofs[2]};
  }
  return in;
}

void AeroCoupling::gather(const Segment& g, const std::vector<double>& all, double* z) const {
  for (int k = 0; k < 6; ++k) z[k] = all[static_cast<std::size_t>(6 * g.a + k)];
  for (int k = 0; k < 6; ++k) z[6 + k] = all[static_cast<std::size_t>(6 * g.b + k)];
}

double AeroCoupling::inflow_ratio(const Segment& g, const Inflow& in, const FrameMotion& f) const {
  if (!rotor_ || !sc_.inflow_model) return 0.0;
  const AeroComponent& comp = sc_.components[static_cast<std::size_t>(g.component)];
  const double r = comp.segments[static_cast<std::size_t>(g.index)].acp.r;
  return sc_.inflow_model->inflow_ratio(in.condition, in.drive, std::span<const double>(in.states, static_cast<std::size_t>(in.count)),
                                        r / sc_.radius, f.azimuth + comp.azimuth_offset);
}

bool AeroCoupling::follows_moments(const Inflow& in) const {
  // Whether the inflow model's velocities depend on the roll and pitch coefficients it is driven
  // with (probed over the disk): when they do not, the consistent solve and the tangents skip them.
  if (inflow_states_ > 0 || !sc_.inflow_model) return false;
  RotorLoads other = in.drive;
  other.cl += 1e-3, other.cm -= 1e-3;
  for (double r : {0.3, 0.7, 1.0})
    for (double psi : {0.0, 1.3, 2.9, 4.4})
      if (sc_.inflow_model->inflow_ratio(in.condition, in.drive, {}, r, psi) != sc_.inflow_model->inflow_ratio(in.condition, other, {}, r, psi))
        return true;
  return false;
}

AeroCoupling::Frames AeroCoupling::frames(const FrameMotion& f, double t) const {
  Frames fr;
  fr.now = f;
  if (rates_) fr.before = frame_at_(t - rate_step()), fr.after = frame_at_(t + rate_step());
  return fr;
}

AeroCoupling::Section AeroCoupling::section(const Segment& g, const double* z, const double* zd, const double* zdd, const Frames& fr) const {
  const AeroComponent& comp = sc_.components[static_cast<std::size_t>(g.component)];
  const AeroComputationPoint& acp = comp.segments[static_cast<std::size_t>(g.index)].acp;
  const bool two = g.b != g.a;
  auto motion = [&](const double* q, const double* qd) {
    const PointMotion a = aero::node_motion(positions_[static_cast<std::size_t>(g.a)], 0.0, q, qd);
    const PointMotion b = two ? aero::node_motion(positions_[static_cast<std::size_t>(g.b)], 0.0, q + 6, qd + 6) : a;
    return aero::linked_motion(acp.link, a, b);
  };
  auto kinematics = [&](const PointMotion& pm, const FrameMotion& ff) {
    return section_kinematics(acp, comp, pm, ff, Eigen::Vector3d::Zero(), sc_.air_density, sc_.speed_of_sound);
  };
  Section s;
  const PointMotion pm = motion(z, zd);
  s.now = kinematics(pm, fr.now);
  if (rotor_) s.sin_psi = std::sin(fr.now.azimuth + comp.azimuth_offset), s.cos_psi = std::cos(fr.now.azimuth + comp.azimuth_offset);
  s.rotation = aero::rotation_of(pm.rotation);
  s.Ta = aero::tangent_of(Eigen::Vector3d(z[3], z[4], z[5]));
  if (two) s.Tb = aero::tangent_of(Eigen::Vector3d(z[9], z[10], z[11]));
  if (rates_) {
    // Time rates of the section inputs (unsteady models): the state advanced by +-h.
    // Step 1e-3 of the rotor's (or the flow's) time scale: truncation ~1e-7 of the rates, round-off
    // ~1e-10 of them (a smaller step loses the apparent-mass tangents in round-off).
    const double h = rate_step();
    double zm[12], zp[12], zdm[12], zdp[12];
    for (int i = 0; i < 12; ++i) {
      zm[i] = z[i] - h * zd[i] + 0.5 * h * h * zdd[i], zp[i] = z[i] + h * zd[i] + 0.5 * h * h * zdd[i];
      zdm[i] = zd[i] - h * zdd[i], zdp[i] = zd[i] + h * zdd[i];
    }
    s.before = kinematics(motion(zm, zdm), fr.before);
    s.after = kinematics(motion(zp, zdp), fr.after);
  }
  return s;
}

std::vector<AeroCoupling::Section> AeroCoupling::sections(const std::vector<double>& q, const std::vector<double>& qd,
                                                          const std::vector<double>& qdd, const Frames& fr) const {
  std::vector<Section> out(segments_.size());
  double z[12], zd[12], zdd[12];
  for (std::size_t i = 0; i < segments_.size(); ++i) {
    gather(segments_[i], q, z), gather(segments_[i], qd, zd), gather(segments_[i], qdd, zdd);
    out[i] = section(segments_[i], z, zd, zdd, fr);
  }
  return out;
}

void AeroCoupling::loads(const Segment& g, const Section& s, const double* x, const double* xd, const Inflow& in, double lambda, double t,
                         const FrameMotion& f, bool link, SegmentResult& out, AcpLoads* report) const {
  const AeroComponent& comp = sc_.components[static_cast<std::size_t>(g.component)];
  const Aerosegment& seg = comp.segments[static_cast<std::size_t>(g.index)];
  const AeroComputationPoint& acp = seg.acp;

  // Induced velocity at the undeformed ACP, along the shaft.
  const double psi = rotor_ ? f.azimuth + comp.azimuth_offset : 0.0;
  const Eigen::Vector3d induced(0, 0, -lambda * speed_);
  SectionKinematics k = s.now;
  add_air_velocity(k, comp, induced);
  if (rates_) {
    SectionKinematics before = s.before, after = s.after;
    add_air_velocity(before, comp, induced), add_air_velocity(after, comp, induced);
    section_rates(k, before, after, rate_step());
  }
  SectionInput& sin = k.input;
  sin.radius_fraction = rotor_ ? acp.r / sc_.radius : 0.0;
  sin.time = t;

  const Airloads& model = *sc_.airloads_model;
  const int na = model.state_count();
  SectionOutput o;
  double deriv[32];
  if (na > 32) throw Error(fmt::format("airloads model '{}' has {} states; the coupling handles up to 32 per section", sc_.airloads, na));
  model.evaluate(sin, std::span<const double>(x, static_cast<std::size_t>(na)), o, std::span<double>(deriv, static_cast<std::size_t>(na)));

  // Loads per span at the elastic axis (frame axes).
  const Eigen::Matrix3d& B = k.axes;
  const double lead = comp.lead >= 0 ? 1.0 : -1.0;
  const double V = k.speed;
  Eigen::Vector3d eL = B.col(2), eD = -lead * B.col(1);
  if (V > 0.0) eL = (sin.ut * B.col(2) + sin.up * lead * B.col(1)) / V, eD = (-sin.ut * lead * B.col(1) + sin.up * B.col(2)) / V;
  const Eigen::Vector3d F = o.lift * eL + o.drag * eD + o.radial * B.col(0);
  const double w = seg.width() * in.load_scale;
  const Eigen::Vector3d Fw = w * F;

  out.states.resize(na);
  for (int i = 0; i < na; ++i) out.states[i] = g.state_scale * (xd[i] - deriv[i]);
  out.coefficients.setZero(), out.thrust = 0.0;
  if (rotor_) {
    const double Fz = Fw.z(), r = acp.r;
    out.thrust = Fz / force_scale_;
    out.coefficients = Eigen::Vector3d(out.thrust, Fz * r * s.sin_psi / moment_scale_, -Fz * r * s.cos_psi / moment_scale_);
  }
  if (!link && !report) return;

  const double theta = sin.theta;
  const Eigen::Vector3d chord_lead = std::cos(theta) * lead * B.col(1) + std::sin(theta) * B.col(2);
  const Eigen::Vector3d M = o.moment * lead * B.col(0) + (acp.qc_offset * chord_lead).cross(F);
  if (report) {
    report->psi = rotor_ ? std::fmod(std::fmod(psi, 2 * pi) + 2 * pi, 2 * pi) : 0.0;
    report->kinematics = k;
    report->inflow_ratio = lambda;
    report->induced_velocity = induced;
    report->out = o;
    report->force = F, report->moment = M;
    report->normal_force = F.dot(B.col(2));
  }
  if (!link) return;

  // Virtual work through the link.
  const Eigen::Vector3d arm = s.rotation * acp.link.offset + acp.ea_offset * chord_lead;
  const Eigen::Vector3d Mw = w * M + w * arm.cross(F);
  const bool two = g.b != g.a;
  const double eta = two ? acp.link.eta : 0.0;
  out.link.setZero();
  out.link.segment<3>(0) = -(1 - eta) * Fw;
  out.link.segment<3>(3) = -(1 - eta) * (s.Ta.transpose() * Mw);
  if (two) {
    out.link.segment<3>(6) = -eta * Fw;
    out.link.segment<3>(9) = -eta * (s.Tb.transpose() * Mw);
  }
}

Eigen::Vector3d AeroCoupling::coefficients(const std::vector<Section>& s, const Eigen::VectorXd& internal, const Eigen::VectorXd& internal_d,
                                           const Inflow& in, double t, const FrameMotion& f) const {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  SegmentResult r;
  for (std::size_t i = 0; i < segments_.size(); ++i) {
    const Segment& g = segments_[i];
    const int x0 = inflow_dofs_ + g.states;
    loads(g, s[i], internal.data() + x0, internal_d.data() + x0, in, inflow_ratio(g, in, f), t, f, false, r, nullptr);
    c += r.coefficients;
  }
  return c;
}

Eigen::Vector3d AeroCoupling::solve_inflow(const std::vector<Section>& s, const Eigen::VectorXd& internal, const Eigen::VectorXd& internal_d,
                                           Inflow in, double t, const FrameMotion& f) const {
  auto L = [&](const Eigen::Vector3d& c) {
    in.drive = {c[0], c[1], c[2]};
    return coefficients(s, internal, internal_d, in, t, f);
  };
  const Eigen::Vector3d L0 = L(Eigen::Vector3d::Zero());
  // 1. The thrust, bracketed: h(ct) = ct - CT(ct) is negative at 0 and positive at CT(0) when more
  //    induced inflow means less thrust (Illinois false position, moments held at CT(0)'s).
  Eigen::Vector3d c(0.0, L0[1], L0[2]);
  Eigen::Vector3d last = L0;  // the loads at the thrust h() last tried
  auto h = [&](double ct) {
    last = L(Eigen::Vector3d(ct, L0[1], L0[2]));
    return ct - last[0];
  };
  if (L0[0] != 0.0) {
    double a = 0.0, ha = -L0[0], b = L0[0], hb = h(b);
    for (int grow = 0; grow < 8 && ha * hb > 0.0; ++grow) b *= 2.0, hb = h(b);
    if (ha * hb > 0.0)
      throw SolverError(fmt::format("the inflow of rotor '{}' found no thrust consistent with its loads between CT = 0 and {:.6g} (t = {} s)",
                                    sc_.name, b, t));
    int side = 0;
    for (int it = 0; it < 200; ++it) {
      const double m = (a * hb - b * ha) / (hb - ha);
      const double hm = h(m);
      if (hm == 0.0 || std::abs(b - a) <= 4e-16 * std::max(std::abs(a), std::abs(b))) {
        a = b = m;
        break;
      }
      if (hm * hb < 0.0) {
        a = b, ha = hb;
        if (side == 1) ha *= 0.5;
        side = 1;
      } else {
        if (side == -1) ha *= 0.5;
        side = -1;
      }
      b = m, hb = hm;
      if (std::abs(hm) <= 1e-15 * std::abs(m)) break;
    }
    c[0] = b;
  }
  // 2. Newton on all three coefficients (differenced 3 x 3 Jacobian); when the model's velocities
  //    do not depend on the moments, the consistent moments are those of the solved thrust.
  in.drive = {c[0], c[1], c[2]};
  if (!follows_moments(in)) {
    // The moments do not change the inflow: those of the last trial (at c[0]) are consistent.
    const Eigen::Vector3d Lc = L0[0] != 0.0 ? last : L(c);
    return {c[0], Lc[1], Lc[2]};
  }
  for (int it = 0; it < 30; ++it) {
    const Eigen::Vector3d r = c - L(c);
    const double size = std::max(c.cwiseAbs().maxCoeff(), 1e-12);
    if (r.cwiseAbs().maxCoeff() <= 1e-14 * size) return c;
    Eigen::Matrix3d J = Eigen::Matrix3d::Identity();
    for (int j = 0; j < 3; ++j) {
      const double d = 1e-7 * std::max(std::abs(c[j]), 1e-6);
      Eigen::Vector3d cp = c, cm = c;
      cp[j] += d, cm[j] -= d;
      J.col(j) -= (L(cp) - L(cm)) / (2 * d);
    }
    const Eigen::Vector3d step = J.partialPivLu().solve(r);
    c -= step;
    if (!c.allFinite()) break;
    if (step.cwiseAbs().maxCoeff() <= 1e-15 * std::max(c.cwiseAbs().maxCoeff(), 1e-12)) return c;
  }
  throw SolverError(fmt::format("the inflow of rotor '{}' ({}) did not converge with its loads (t = {} s): CT, cl, cm = {:.6g}, {:.6g}, {:.6g}",
                                sc_.name, sc_.inflow, t, c[0], c[1], c[2]));
}

void AeroCoupling::evaluate(const ElementState& st, ElementResult& res) const {
  const int nn = static_cast<int>(node_names_.size()), N = 6 * nn, ni = internal_state_count(), n = N + ni;
  std::vector<double> q(st.q.data(), st.q.data() + N), qd(st.qd.data(), st.qd.data() + N), qdd(st.qdd.data(), st.qdd.data() + N);
  const Eigen::VectorXd X = st.q.tail(ni), Xd = st.qd.tail(ni);
  const FrameMotion& f = st.frame;
  const double t = st.time;
  Inflow in = inflow_at(f, X.data());
  in.load_scale = st.load_scale;
  const Frames fr = frames(f, t);
  const std::vector<Section> base = sections(q, qd, qdd, fr);
  if (consistent_) {
    const Eigen::Vector3d drive = solve_inflow(base, X, Xd, in, t, f);
    in.drive = {drive[0], drive[1], drive[2]};
  }
  const bool moments = follows_moments(in);
  const int na = sc_.airloads_model->state_count();
  const bool jac = res.want_jacobians;
  // The inflow variables: the model's states, the lagged coefficients, or the consistent ones.
  const int nv = inflow_states_ > 0 ? inflow_states_ : (rotor_ && sc_.inflow_model) ? 3 : 0;
  // 1. Every segment's loads at this state: the residual, the rotor's totals and each section's
  //    share of the thrust (for inflow models that resolve the disk loading).
  const std::size_t ns = segments_.size();
  Eigen::Vector3d total = Eigen::Vector3d::Zero();
  SegmentResult r, rp, rm;
  std::vector<double> lambdas(ns);
  std::vector<SectionThrust> thrusts(ns);
  for (std::size_t si = 0; si < ns; ++si) {
    const Segment& g = segments_[si];
    const int x0 = inflow_dofs_ + g.states;
    lambdas[si] = inflow_ratio(g, in, f);  // the same for every perturbation of the structure
    loads(g, base[si], X.data() + x0, Xd.data() + x0, in, lambdas[si], t, f, true, r, nullptr);
    const int links = g.b != g.a ? 12 : 6;
    for (int i = 0; i < links; ++i) res.residual[i < 6 ? 6 * g.a + i : 6 * g.b + (i - 6)] += r.link[i];
    for (int i = 0; i < na; ++i) res.residual[N + x0 + i] += r.states[i];
    total += r.coefficients;
    const AeroComponent& comp = sc_.components[static_cast<std::size_t>(g.component)];
    thrusts[si] = {comp.segments[static_cast<std::size_t>(g.index)].acp.r / std::max(sc_.radius, 1e-300), f.azimuth + comp.azimuth_offset,
                   r.thrust};
  }

  // 2. The inflow states' rows S (x' - f(x, loads)) = 0 and, for the tangents, their derivatives
  //    by the loads: by each section's thrust share (W, models that read the sections) or by CT,
  //    cl, cm (FL).
  const int v0 = N;  // first inflow DOF (when the inflow has DOFs)
  const bool per_section = inflow_states_ > 0 && sc_.inflow_model->uses_section_loads();
  const double S = rotor_ && sc_.omega > 0 ? force_scale_ / sc_.omega : 1.0;
  Eigen::MatrixXd Fx, FL, W, Fv;  // df/dx; df/d(CT, cl, cm); -S df/dc_q per section; -S sum_q df/dc_q dc_q/dv
  if (inflow_states_ > 0) {
    RotorLoads drive{total[0], total[1], total[2]};
    if (per_section) drive.sections = thrusts;
    std::vector<double> fx(static_cast<std::size_t>(nv)), fp(fx.size()), fm(fx.size());
    const std::span<const double> xs_in(in.states, static_cast<std::size_t>(nv));
    sc_.inflow_model->derivatives(in.condition, drive, xs_in, fx);
    for (int i = 0; i < nv; ++i) res.residual[v0 + i] += S * (Xd[i] - fx[static_cast<std::size_t>(i)]);
    if (jac) {
      auto column = [&](Eigen::MatrixXd& A, int j, double d) {
        for (int i = 0; i < nv; ++i) A(i, j) = (fp[static_cast<std::size_t>(i)] - fm[static_cast<std::size_t>(i)]) / (2 * d);
      };
      Fx.resize(nv, nv);
      if (!sc_.inflow_model->state_jacobian(in.condition, drive, xs_in, Fx)) {
        std::vector<double> p(in.states, in.states + nv);
        for (int j = 0; j < nv; ++j) {
          const double d = fd_step * std::max(std::abs(p[static_cast<std::size_t>(j)]), 1e-3), keep = p[static_cast<std::size_t>(j)];
          p[static_cast<std::size_t>(j)] = keep + d;
          sc_.inflow_model->derivatives(in.condition, drive, p, fp);
          p[static_cast<std::size_t>(j)] = keep - d;
          sc_.inflow_model->derivatives(in.condition, drive, p, fm);
          p[static_cast<std::size_t>(j)] = keep;
          column(Fx, j, d);
        }
      }
      if (per_section) {
        // One section's share moved by +-d moves the totals with it (its arms r sin psi, -r cos psi).
        W.resize(nv, static_cast<Eigen::Index>(ns)), Fv.setZero(nv, nv);
        const double d = fd_step * std::max(std::abs(total[0]), 1e-3);
        for (std::size_t si = 0; si < ns; ++si) {
          SectionThrust& q = thrusts[si];
          const Eigen::Vector3d arm(1.0, q.r * std::sin(q.psi), -q.r * std::cos(q.psi));
          const double keep = q.ct;
          for (const double sign : {1.0, -1.0}) {
            q.ct = keep + sign * d;
            const Eigen::Vector3d c = total + sign * d * arm;
            RotorLoads moved{c[0], c[1], c[2], thrusts};
            sc_.inflow_model->derivatives(in.condition, moved, xs_in, sign > 0 ? fp : fm);
          }
          q.ct = keep;
          column(W, static_cast<int>(si), d);
        }
        W *= -S;
      } else {
        FL.resize(nv, 3);
        for (int j = 0; j < 3; ++j) {
          RotorLoads lp = drive, lm = drive;
          double* a = j == 0 ? &lp.ct : j == 1 ? &lp.cl : &lp.cm;
          double* b = j == 0 ? &lm.ct : j == 1 ? &lm.cl : &lm.cm;
          const double d = fd_step * std::max(std::abs(*a), 1e-3);
          *a += d, *b -= d;
          sc_.inflow_model->derivatives(in.condition, lp, xs_in, fp);
          sc_.inflow_model->derivatives(in.condition, lm, xs_in, fm);
          column(FL, j, d);
        }
      }
    }
  } else if (rotor_ && sc_.inflow_model && !consistent_) {
    // S (tau c' + c - CT(q, q', c)) = 0, thrust row in N, moment rows in N m.
    const Eigen::Vector3d S3(force_scale_, moment_scale_, moment_scale_);
    for (int i = 0; i < 3; ++i) res.residual[v0 + i] += S3[i] * (sc_.inflow_time_constant * Xd[i] + X[i] - total[i]);
  }
  if (!jac) return;

  // 3. Tangents: central differences local to each segment (link forces, state rows, load
  //    coefficients), chained into the inflow rows.
  Eigen::MatrixXd Lz, Lzd, Lzdd, Rv, Lv;  // dCT/d(local DOFs) (K, C, M parts), dR/dv, dCT/dv
  Lz.setZero(3, n), Lzd.setZero(3, n), Lzdd.setZero(3, n), Rv.setZero(n, nv), Lv.setZero(3, nv);
  double z[12], zd[12], zdd[12];
  std::vector<double> xs(static_cast<std::size_t>(std::max(na, 1))), inflow_vars(static_cast<std::size_t>(std::max(nv, 1)));
  for (std::size_t si = 0; si < ns; ++si) {
    const Segment& g = segments_[si];
    const Section& sec = base[si];
    const int x0 = inflow_dofs_ + g.states;
    const double* x = X.data() + x0;
    const double* xd = Xd.data() + x0;
    const double lambda = lambdas[si];
    const int links = g.b != g.a ? 12 : 6;
    auto row = [&](int i) { return i < 6 ? 6 * g.a + i : 6 * g.b + (i - 6); };
    gather(g, q, z), gather(g, qd, zd), gather(g, qdd, zdd);
    // `inflow_rows`: where this segment's thrust share reaches the inflow rows (per_section).
    auto add_column = [&](Eigen::MatrixXd& A, Eigen::MatrixXd& Lc, int col, double d, Eigen::MatrixXd& inflow_rows, int row0) {
      for (int i = 0; i < links; ++i) A(row(i), col) += (rp.link[i] - rm.link[i]) / (2 * d);
      for (int i = 0; i < na; ++i) A(N + x0 + i, col) += (rp.states[i] - rm.states[i]) / (2 * d);
      Lc.col(col) += (rp.coefficients - rm.coefficients) / (2 * d);
      if (per_section) inflow_rows.block(row0, col, nv, 1) += W.col(static_cast<Eigen::Index>(si)) * ((rp.thrust - rm.thrust) / (2 * d));
    };
    for (int level = 0; level < 3; ++level) {
      if (level == 2 && !rates_) break;
      double* v = level == 0 ? z : level == 1 ? zd : zdd;
      Eigen::MatrixXd& A = level == 0 ? res.K : level == 1 ? res.C : res.M;
      Eigen::MatrixXd& Lc = level == 0 ? Lz : level == 1 ? Lzd : Lzdd;
      for (int j = 0; j < links; ++j) {
        const bool rot = j % 6 >= 3;
        const double ref = level == 0 ? (rot ? 1.0 : length_)
                           : level == 1 ? (rot ? speed_ / length_ : speed_)
                                        : (rot ? speed_ * speed_ / (length_ * length_) : speed_ * speed_ / length_);
        const double d = fd_step * std::max(std::abs(v[j]), ref);
        const double keep = v[j];
        v[j] = keep + d;
        loads(g, section(g, z, zd, zdd, fr), x, xd, in, lambda, t, f, true, rp, nullptr);
        v[j] = keep - d;
        loads(g, section(g, z, zd, zdd, fr), x, xd, in, lambda, t, f, true, rm, nullptr);
        v[j] = keep;
        add_column(A, Lc, row(j), d, A, v0);
      }
    }
    // Airloads states: K columns from differences, C analytic (S on the state's own row).
    for (int j = 0; j < na; ++j) {
      std::copy(x, x + na, xs.begin());
      const double d = fd_step * std::max(std::abs(x[j]), 1.0);
      xs[static_cast<std::size_t>(j)] = x[j] + d;
      loads(g, sec, xs.data(), xd, in, lambda, t, f, true, rp, nullptr);
      xs[static_cast<std::size_t>(j)] = x[j] - d;
      loads(g, sec, xs.data(), xd, in, lambda, t, f, true, rm, nullptr);
      add_column(res.K, Lz, N + x0 + j, d, res.K, v0);
      res.C(N + x0 + j, N + x0 + j) += g.state_scale;
    }
    // The inflow variables (a stateless model's moment coefficients only when it uses them).
    for (int j = 0; j < nv; ++j) {
      if (inflow_states_ == 0 && j > 0 && !moments) continue;
      Inflow ip = in, im = in;
      double d = 0.0;
      std::vector<double> plus, minus;
      if (inflow_states_ > 0) {
        std::copy(in.states, in.states + nv, inflow_vars.begin());
        d = fd_step * std::max(std::abs(in.states[j]), 1e-3);
        plus = inflow_vars, minus = inflow_vars;
        plus[static_cast<std::size_t>(j)] += d, minus[static_cast<std::size_t>(j)] -= d;
        ip.states = plus.data(), im.states = minus.data();
      } else {
        double* dp = j == 0 ? &ip.drive.ct : j == 1 ? &ip.drive.cl : &ip.drive.cm;
        double* dm = j == 0 ? &im.drive.ct : j == 1 ? &im.drive.cl : &im.drive.cm;
        d = fd_step * std::max(std::abs(*dp), 1e-3);
        *dp += d, *dm -= d;
      }
      loads(g, sec, x, xd, ip, inflow_ratio(g, ip, f), t, f, true, rp, nullptr);
      loads(g, sec, x, xd, im, inflow_ratio(g, im, f), t, f, true, rm, nullptr);
      add_column(Rv, Lv, j, d, Fv, 0);
    }
  }

  if (!(rotor_ && sc_.inflow_model)) return;
  if (inflow_states_ > 0) {
    if (!per_section) {
      res.K.middleRows(v0, nv) -= S * FL * Lz;
      res.C.middleRows(v0, nv) -= S * FL * Lzd;
      res.M.middleRows(v0, nv) -= S * FL * Lzdd;
      Fv = -S * FL * Lv;
    }
    res.K.block(v0, v0, nv, nv) += Fv - S * Fx;
    res.C.block(v0, v0, nv, nv) += S * Eigen::MatrixXd::Identity(nv, nv);
    res.K.middleCols(v0, nv) += Rv;
  } else if (!consistent_) {
    const Eigen::Vector3d S3(force_scale_, moment_scale_, moment_scale_);
    res.K.middleRows(v0, 3) -= S3.asDiagonal() * Lz;
    res.C.middleRows(v0, 3) -= S3.asDiagonal() * Lzd;
    res.M.middleRows(v0, 3) -= S3.asDiagonal() * Lzdd;
    res.K.block(v0, v0, 3, 3) += S3.asDiagonal() * (Eigen::Matrix3d::Identity() - Lv);
    res.C.block(v0, v0, 3, 3) += sc_.inflow_time_constant * Eigen::Matrix3d(S3.asDiagonal());
    res.K.middleCols(v0, 3) += Rv;
  } else {
    // c = CT(q, q', c): dc = (I - dCT/dc)^{-1} (dCT/dq dq + ...), carried into every row.
    const Eigen::Matrix3d A = Eigen::Matrix3d::Identity() - Lv;
    const Eigen::PartialPivLU<Eigen::Matrix3d> lu(A);
    res.K += Rv * lu.solve(Lz);
    res.C += Rv * lu.solve(Lzd);
    res.M += Rv * lu.solve(Lzdd);
  }
}

void AeroCoupling::report(const ElementState& st, int index, AeroLoads& out) const {
  const int nn = static_cast<int>(node_names_.size()), N = 6 * nn, ni = internal_state_count();
  std::vector<double> q(st.q.data(), st.q.data() + N), qd(st.qd.data(), st.qd.data() + N), qdd(st.qdd.data(), st.qdd.data() + N);
  const Eigen::VectorXd X = st.q.tail(ni), Xd = st.qd.tail(ni);
  const FrameMotion& f = st.frame;
  Inflow in = inflow_at(f, X.data());
  in.load_scale = st.load_scale;
  const std::vector<Section> base = sections(q, qd, qdd, frames(f, st.time));
  if (consistent_) {
    const Eigen::Vector3d c = solve_inflow(base, X, Xd, in, st.time, f);
    in.drive = {c[0], c[1], c[2]};
  }
  RotorAeroLoads rotor;
  rotor.name = sc_.name, rotor.supercomponent = index;
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), moment = Eigen::Vector3d::Zero(), total = Eigen::Vector3d::Zero();
  double lambda_area = 0.0, area = 0.0;
  SegmentResult r;
  for (std::size_t si = 0; si < segments_.size(); ++si) {
    const Segment& g = segments_[si];
    const int x0 = inflow_dofs_ + g.states;
    AcpLoads a;
    a.supercomponent = index, a.component = g.component, a.segment = g.index;
    loads(g, base[si], X.data() + x0, Xd.data() + x0, in, inflow_ratio(g, in, f), st.time, f, false, r, &a);
    const Aerosegment& seg = sc_.components[static_cast<std::size_t>(g.component)].segments[static_cast<std::size_t>(g.index)];
    const double w = seg.width() * in.load_scale;
    force += w * a.force;
    moment += w * (a.kinematics.position.cross(a.force) + a.moment);
    total += r.coefficients;
    lambda_area += a.inflow_ratio * std::abs(seg.acp.r) * seg.width(), area += std::abs(seg.acp.r) * seg.width();
    out.acps.push_back(std::move(a));
  }
  if (!rotor_) return;
  const Eigen::Matrix3d shaft = Eigen::AngleAxisd(sc_.direction * f.azimuth, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  rotor.omega = sc_.omega, rotor.radius = sc_.radius, rotor.density = sc_.air_density;
  // Solidity N c / (pi R) with the blade's mean chord over its aerodynamic span (a root cutout
  // does not lower it: the usual definition for rectangular blades).
  double planform = 0.0, span = 0.0;
  if (!sc_.components.empty())
    for (const auto& s : sc_.components.front().segments) planform += s.acp.chord * s.width(), span += s.width();
  rotor.solidity = span > 0.0 ? sc_.blades * (planform / span) / (pi * sc_.radius) : 0.0;
  const Eigen::Vector3d u = -f.origin_velocity;  // as inflow_at: the air relative to the hub
  rotor.mu = std::hypot(u.x(), u.y()) / speed_, rotor.mu_z = -u.z() / speed_;
  rotor.lambda_i = area > 0.0 ? lambda_area / area : 0.0;
  rotor.force_shaft = shaft * force, rotor.moment_shaft = shaft * moment;
  rotor.force_global = f.orientation * force, rotor.moment_global = f.orientation * moment;
  rotor.thrust = rotor.force_shaft.z(), rotor.h_force = rotor.force_shaft.x(), rotor.y_force = rotor.force_shaft.y();
  rotor.roll = rotor.moment_shaft.x(), rotor.pitch = rotor.moment_shaft.y();
  rotor.torque = -sc_.direction * rotor.moment_shaft.z();
  rotor.power = rotor.torque * sc_.omega;
  rotor.ct = rotor.thrust / force_scale_, rotor.cq = rotor.torque / moment_scale_, rotor.cp = rotor.cq;
  rotor.ct_sigma = rotor.solidity > 0.0 ? rotor.ct / rotor.solidity : 0.0;
  rotor.inflow_ct = total[0], rotor.inflow_cl = total[1], rotor.inflow_cm = total[2];
  if (inflow_states_ > 0) rotor.inflow_states.assign(X.data(), X.data() + inflow_states_);
  else if (sc_.inflow_model) rotor.inflow_states = {in.drive.ct, in.drive.cl, in.drive.cm};
  out.rotors.push_back(std::move(rotor));
}

}  // namespace rk
