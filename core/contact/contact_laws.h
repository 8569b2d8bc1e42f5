// Contact laws of the DEM as pure functions of kinematics, parameters and history (docs/design.md,
// contact/): no particle or boundary pointers, so each law is testable alone.
//  - normal spring-dashpot, Teixeira et al. eq. 5, never tensile; damping from the restitution coefficient,
//    both the classical unclipped relation and its inverse for the clipped force (Schwager &
//    Poeschel, Granular Matter 9 (2007) 465);
//  - tangential Cundall-Strack spring-dashpot with Coulomb cap, Teixeira et al. eq. 6;
//  - disc-disc kinematics, effective masses, the critical time step.
// Sign conventions: the normal n points from disc 1 to disc 2; every returned force is the force
// ON DISC 2 (disc 1 receives its opposite); angles and torques are counter-clockwise positive.
// The small laws called once per contact and per step (normal_force, damping_coefficient, the
// effective masses, disc_pair_kinematics, contact_torques, tangential_force) are defined inline
// below, so that the engine's contact loop (another translation unit) can inline them; the
// restitution inversions and the time-step helpers live in contact_laws.cpp.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace iw {

// ---------------------------------------------------------------------------- normal (eq. 5)

/// Normal force magnitude [N], Teixeira et al. eq. 5: F_n = k_n delta + c_n d(delta)/dt, clipped at 0
/// (a contact never pulls). 0 when delta <= 0 (no contact).
/// k_n [N/m], c_n [N s/m], delta: overlap [m], delta_dot: its rate [m/s].
[[nodiscard]] inline double normal_force(double k_n, double c_n, double delta, double delta_dot) {
  if (delta <= 0.0) {
    return 0.0;
  }
  // Clip: a dashpot on a separating pair would otherwise pull the discs together.
  return std::max(0.0, k_n * delta + c_n * delta_dot);
}

/// Damping ratio of the linear dashpot that returns restitution e in (0, 1] IF the force may
/// turn tensile (the contact ends when the overlap returns to 0):
/// zeta = -ln e / sqrt(pi^2 + ln^2 e).
[[nodiscard]] double damping_ratio_from_restitution(double e);

/// Restitution of a binary collision under the clipped law normal_force(): the contact ends when
/// k x + c x' reaches 0, before the overlap closes. Closed form from the damped-oscillator
/// solution, for every damping ratio zeta >= 0 (under-, critically and over-damped).
[[nodiscard]] double clipped_restitution(double zeta);

/// Inverse of clipped_restitution(): the damping ratio for which the clipped law returns exactly
/// e in (0, 1] (bisection on the monotone closed form, to ~1e-14 in zeta). e = 1 gives 0.
[[nodiscard]] double clipped_damping_ratio_for_restitution(double e);

/// Duration [s] of a binary collision under the CLIPPED law normal_force(), times omega =
/// sqrt(k / m_eff): the force k x + c x' returns to 0 at omega_d t = pi - 2 asin(zeta), so
/// omega t = (pi - 2 asin zeta) / sqrt(1 - zeta^2). Requires 0 <= zeta < 1.
[[nodiscard]] double clipped_contact_phase(double zeta);

/// The tangential spring k_t / k_n for which a solid disc (I = m r^2 / 2) striking a surface
/// without spin, its contact sticking, leaves with its centre's tangential velocity R_t times
/// the one it came with (docs/design.md, "Tangential restitution R_t"). The contact point's
/// tangential velocity u obeys m_t u'' = -k_t u with m_t = m_n / 3 for every pair of solid discs
/// and a disc on a wall; undamped, it ends the contact at u0 cos(omega_t t_c); the centre keeps
/// v_t (1 - (1 + beta) / 3) for u_end = -beta u0, so beta = 2 - 3 R_t and
/// k_t / k_n = (1/3) (arccos(-beta) / (omega t_c))^2, omega t_c from clipped_contact_phase()
/// of the normal law's damping ratio zeta_n. R_t in [1/3, 1] (1/3: the contact point's velocity
/// reversed; 1: no tangential force).
[[nodiscard]] double tangential_stiffness_ratio_for_restitution(double r_t, double zeta_n);

/// Mutual approach [m] of the axes of two elastic cylinders in line contact under a load p
/// [N per m of length] (Hertz; Johnson, Contact Mechanics, 1985, pp. 99-104, after Puttock &
/// Thwaite, CSIRO 1969): delta = (2 p / pi) [c1 (ln(4 r1 / b) - 1/2) + c2 (ln(4 r2 / b) - 1/2)],
/// the contact half-width b = sqrt(4 p R (c1 + c2) / pi), 1/R = 1/r1 + 1/r2, with the
/// compliances c_i = (1 - nu_i^2) / E_i [1/Pa] (0: a rigid body). Radii [m] > 0.
[[nodiscard]] double line_contact_approach(double p, double r1, double c1, double r2, double c2);

/// The linear spring equivalent to that line contact in a collision: at speed v [m/s] of
/// effective mass m_eff [kg] over a length t [m], the largest approach delta_max is where the
/// contact's work t * integral p d(delta) reaches m_eff v^2 / 2; the spring k = m_eff v^2 /
/// delta_max^2 [N/m] stores that energy at the same approach. Also its contact duration
/// pi sqrt(m_eff / k) [s] and the largest force t p_max of the line contact [N].
struct LineContactEquivalent {
  double k = 0.0, overlap = 0.0, duration = 0.0, force = 0.0;
};
[[nodiscard]] LineContactEquivalent line_contact_equivalent(double m_eff, double v, double t,
                                                            double r1, double c1, double r2,
                                                            double c2);

/// Dashpot coefficient c = 2 zeta sqrt(m k) [N s/m] (m: the effective mass of the spring).
[[nodiscard]] inline double damping_coefficient(double zeta, double m, double k) {
  return 2.0 * zeta * std::sqrt(m * k);
}

/// Duration [s] of a binary collision under the UNCLIPPED linear spring-dashpot:
/// t_c = pi / sqrt(omega^2 - beta^2), omega^2 = k / m_eff, beta = c / (2 m_eff).
/// Requires an under-damped contact (beta < omega).
[[nodiscard]] double unclipped_contact_duration(double k, double m_eff, double c);

// ---------------------------------------------------------------------- masses and time step

/// Effective (reduced) mass m1 m2 / (m1 + m2); an infinite mass (a rigid boundary) gives the other.
[[nodiscard]] inline double effective_mass(double m1, double m2) {
  if (std::isinf(m1)) {
    return m2;
  }
  if (std::isinf(m2)) {
    return m1;
  }
  return m1 * m2 / (m1 + m2);
}

/// Effective mass of the tangential spring, with rotational inertia:
/// 1/m_t = 1/m1 + 1/m2 + r1^2/I1 + r2^2/I2 (m_eff / 3 for two solid discs). Infinite masses or
/// inertias (a rigid boundary) contribute 0.
[[nodiscard]] inline double tangential_effective_mass(double m1, double m2, double r1, double r2,
                                                      double i1, double i2) {
  // A tangential impulse J at the contact point changes the contact-point velocity of disc k by
  // J / m_k (translation) plus r_k^2 J / I_k (rotation): the compliances add.
  // Finite masses and inertias (two discs): the same sum over one common denominator,
  //   m_t = m1 m2 I1 I2 / ((m1 + m2) I1 I2 + (r1^2 I2 + r2^2 I1) m1 m2),
  // one division instead of five. Taken only when numerator and denominator are normal numbers
  // (no overflow, underflow, zero or infinity); otherwise the term-by-term sum below.
  const double mm = m1 * m2;
  const double ii = i1 * i2;
  const double num = mm * ii;
  const double den = (m1 + m2) * ii + (r1 * r1 * i2 + r2 * r2 * i1) * mm;
  if (std::isnormal(num) && std::isnormal(den)) {
    return num / den;
  }
  auto inv = [](double v) { return std::isinf(v) ? 0.0 : 1.0 / v; };
  const double inv_mt = inv(m1) + inv(m2) + r1 * r1 * inv(i1) + r2 * r2 * inv(i2);
  return 1.0 / inv_mt;
}

/// Critical time step [s] of the central-difference (leapfrog / velocity Verlet) scheme for a
/// damped 1-DOF oscillator with the damping force taken from the half-step velocity of the
/// previous step: dt_crit = (2 / omega) (sqrt(1 + zeta^2) - zeta), omega = sqrt(k / m)
/// (Belytschko, Liu & Moran, Nonlinear FE, sec. 6.3). k [N/m], m [kg], zeta >= 0.
[[nodiscard]] double critical_time_step(double k, double m, double zeta);

// ------------------------------------------------------------- the normal law, discretized
// docs/design.md, "Restitution at the user's step": the dashpot above, evaluated at the step's
// force evaluation with the half-step rate, returns a restitution that depends on where in a
// step the contact began (+-8 % at 8 steps per contact) and lies about 2 % low on average. Two
// corrections bring it within about 1 % at the default step:
//  - onset_damping_share(): the first evaluation of a contact credits its force over a whole
//    step, but the dashpot's force jumps at the touch, so it takes the share of the step the
//    contact really spans;
//  - DiscreteDamping: the damping ratio for which the scheme itself (not the continuous ODE)
//    returns e, as a function of omega dt.

/// Share of the dashpot in a contact's first force evaluation, from the overlap delta [m], its
/// rate delta_dot [m/s] (the half-step rate, with which the positions moved) and the step dt [s].
/// The pair was apart at the previous step when delta <= delta_dot dt; the touch was then
/// phi = delta / (delta_dot dt) of a step ago, and the impulse this evaluation stands for spans
/// 1/2 + phi of a step of the dashpot's force. Otherwise (an established contact) 1.
[[nodiscard, gnu::always_inline]] inline double onset_damping_share(double delta,
                                                                    double delta_dot,
                                                                    double dt) {
  const double step = delta_dot * dt;
  if (delta > 0.0 && step > 0.0 && delta <= step) {
    return 0.5 + delta / step;
  }
  return 1.0;
}

/// Restitution of one binary collision under the discrete scheme: velocity Verlet on
/// m x'' = -F_n, F_n = normal_force(k, c share, delta, rate at the half step), share from
/// onset_damping_share(). Normalized to m = k = 1 and an approach speed of 1; omega_dt is
/// omega dt = dt sqrt(k / m_eff), phase in [0, 1) the fraction of a step between the last
/// evaluation apart and the touch. The scheme's result, not a closed form.
[[nodiscard]] double discrete_restitution(double zeta, double omega_dt, double phase);

/// The damping ratio the discrete scheme needs for a restitution: zeta(omega dt) =
/// zeta0 (1 + a1 w + a2 w^2), w = min(omega dt, w_max), zeta0 the continuous
/// clipped_damping_ratio_for_restitution(). a1 = a2 = 0 is the continuous law.
struct DiscreteDamping {
  double a1 = 0.0, a2 = 0.0;
  double w_max = 0.0;   ///< fitted up to here, held beyond
  [[nodiscard, gnu::always_inline]] double ratio(double omega_dt) const {
    const double w = std::min(omega_dt, w_max);
    return 1.0 + w * (a1 + a2 * w);
  }
};

/// Fits DiscreteDamping for restitution e in (0, 1]. With w_c = omega dt_crit (the
/// critical_time_step() of zeta0), at w = 0.075, 0.15, 0.225 and 0.3 w_c (the default step,
/// 0.2 dt_crit on the lightest pair, is 0.2 w_c there and less elsewhere) it finds by bisection
/// the ratio for which the scheme's restitution, halfway between its extremes over 16 onset
/// phases, is e; then a1, a2 by least squares, w_max = 0.3 w_c. Where the scheme cannot return
/// e at a point the fit stops at the points before it (none: the continuous law). Memoized.
[[nodiscard]] DiscreteDamping discrete_damping_for_restitution(double e);

// -------------------------------------------------------------------------- kinematics

/// Relative kinematics of two discs.
struct DiscPairKinematics {
  double overlap;                      ///< delta = r1 + r2 - |p2 - p1| [m] (> 0 in contact)
  Eigen::Vector2d normal;              ///< unit normal from disc 1 to disc 2 [-]
  double overlap_rate;                 ///< d(delta)/dt = -(v2 - v1) . n [m/s]
  Eigen::Vector2d tangential_velocity; ///< tangential part of the velocity of disc 2's contact
                                       ///< point relative to disc 1's [m/s]
};

/// Kinematics of discs 1 and 2 (centres p [m], velocities v [m/s], angular velocities omega
/// [rad/s], radii r [m]). The contact points are p1 + r1 n and p2 - r2 n; their velocities are
/// v + omega x arm. Coincident centres get n = (1, 0) (arbitrary but finite).
[[nodiscard, gnu::always_inline]] inline DiscPairKinematics disc_pair_kinematics(
    const Eigen::Vector2d& p1, const Eigen::Vector2d& v1, double omega1, double r1,
    const Eigen::Vector2d& p2, const Eigen::Vector2d& v2, double omega2, double r2) {
  // Written out in components (the same operations as the vector form d = p2 - p1,
  // n = d / |d|, vc = v + omega x arm, vrel = vc2 - vc1, v_t = vrel - (vrel . n) n): the
  // engine's contact loop runs this for every neighbour pair of every step.
  const double dx = p2.x() - p1.x();
  const double dy = p2.y() - p1.y();
  const double dist = std::sqrt(dx * dx + dy * dy);
  // Both components divided in one packed division (the same quotients as two scalar ones).
  Eigen::Vector2d n(1.0, 0.0);
  if (dist > 0.0) {
    n = Eigen::Vector2d(dx, dy) / dist;
  }
  const double nx = n.x();
  const double ny = n.y();
  // omega x arm = (-omega arm_y, omega arm_x), arms r1 n (disc 1) and -r2 n (disc 2).
  const double vc1x = v1.x() + -omega1 * (r1 * ny);
  const double vc1y = v1.y() + omega1 * (r1 * nx);
  const double vc2x = v2.x() + -omega2 * (-r2 * ny);
  const double vc2y = v2.y() + omega2 * (-r2 * nx);
  const double vrx = vc2x - vc1x;
  const double vry = vc2y - vc1y;
  const double vrn = vrx * nx + vry * ny;
  DiscPairKinematics k;
  k.overlap = r1 + r2 - dist;
  k.normal = n;
  // The spin terms are tangential, so the normal rate is that of the centres.
  k.overlap_rate = -((v2.x() - v1.x()) * nx + (v2.y() - v1.y()) * ny);
  k.tangential_velocity = {vrx - vrn * nx, vry - vrn * ny};
  return k;
}

/// Torques [N m] on discs 1 and 2 from a contact force f_on_2 [N] acting on disc 2 (and -f_on_2
/// on disc 1) at the contact points p1 + r1 n and p2 - r2 n.
struct PairTorques {
  double on_1;
  double on_2;
};
[[nodiscard]] inline PairTorques contact_torques(const Eigen::Vector2d& n, double r1, double r2,
                                                 const Eigen::Vector2d& f_on_2) {
  // (r1 n) x (-f_on_2) and (-r2 n) x f_on_2, in components.
  const double fx = f_on_2.x();
  const double fy = f_on_2.y();
  return {(r1 * n.x()) * -fy - (r1 * n.y()) * -fx, (-r2 * n.x()) * fy - (-r2 * n.y()) * fx};
}

// ------------------------------------------------------------------- tangential (eq. 6)

/// Result of one step of the tangential law.
struct TangentialResult {
  Eigen::Vector2d force;        ///< tangential force on disc 2 [N]
  Eigen::Vector2d spring;       ///< updated spring elongation xi [m]
  bool sliding;                 ///< Coulomb cap active this step
  double friction_dissipation;  ///< energy dissipated by sliding this step [J]: mu F_n times the
                                ///< slip, the part of the trial elongation not kept in the spring
};

/// Cundall-Strack tangential law, Teixeira et al. eq. 6. xi_prev: spring of the previous step [m]; n: unit
/// contact normal (current); v_t: tangential relative velocity of disc 2's contact point with
/// respect to disc 1's [m/s] (from disc_pair_kinematics); dt [s]; k_t [N/m]; c_t [N s/m];
/// mu [-]; f_n: normal force magnitude (>= 0) [N].
/// Steps: xi is rotated into the current tangent line (normal part removed, length kept, since
/// the pair has rotated, not stretched); xi += v_t dt; F_t = -(k_t xi + c_t v_t); if
/// |F_t| > mu F_n, F_t is scaled to mu F_n and xi is reset to -F_t / k_t, so that
/// k_t |xi| = mu F_n: no spring energy is stored beyond the Coulomb limit.
[[nodiscard, gnu::always_inline]] inline TangentialResult tangential_force(const Eigen::Vector2d& xi_prev,
                                                       const Eigen::Vector2d& n,
                                                       const Eigen::Vector2d& v_t, double dt,
                                                       double k_t, double c_t, double mu,
                                                       double f_n) {
  // Rotate the spring with the pair: drop its normal part, keep its length. In 2D the tangent
  // line of the unit normal n is spanned by t = (-n_y, n_x), so the projection of xi_prev is
  // (xi_prev . t) t and, rescaled to the length of xi_prev, xi = sign(xi_prev . t) |xi_prev| t
  // (a spring along n, with no tangential part, has no direction to keep: it is dropped).
  // (Components written out: the engine runs this for every contact of every step.)
  const double tx = -n.y();
  const double ty = n.x();
  const double prev_x = xi_prev.x();
  const double prev_y = xi_prev.y();
  const double along = prev_x * tx + prev_y * ty;
  double xi_x = 0.0;
  double xi_y = 0.0;
  if (along != 0.0) {
    const double len = std::copysign(std::sqrt(prev_x * prev_x + prev_y * prev_y), along);
    xi_x = len * tx;
    xi_y = len * ty;
  }
  xi_x += v_t.x() * dt;
  xi_y += v_t.y() * dt;
  const double fx = -(k_t * xi_x + c_t * v_t.x());
  const double fy = -(k_t * xi_y + c_t * v_t.y());

  TangentialResult out;
  out.force = {fx, fy};
  out.spring = {xi_x, xi_y};
  out.sliding = false;
  out.friction_dissipation = 0.0;
  const double cap = mu * std::max(f_n, 0.0);
  // |F_t| > cap, compared in squares: the square root is only needed when sliding.
  if (fx * fx + fy * fy > cap * cap) {
    const Eigen::Vector2d xi(xi_x, xi_y);
    const double f = out.force.norm();
    out.sliding = true;
    out.force = f > 0.0 ? Eigen::Vector2d(out.force * (cap / f)) : Eigen::Vector2d::Zero();
    // The spring carries exactly the Coulomb force; the rest of the trial elongation is slip.
    out.spring = k_t > 0.0 ? Eigen::Vector2d(-out.force / k_t) : Eigen::Vector2d::Zero();
    out.friction_dissipation = cap * (xi - out.spring).norm();
  }
  return out;
}

}  // namespace iw
