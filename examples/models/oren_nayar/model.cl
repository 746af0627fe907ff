// Oren-Nayar diffuse reflection (M. Oren and S. K. Nayar, "Generalization of Lambert's
// reflectance model", SIGGRAPH 1994), the qualitative model of their section 4:
//   L_r = kd T n.L (A + B max(0, cos(phi_i - phi_r)) sin(alpha) tan(beta)),
//   A = 1 - 0.5 s^2 / (s^2 + 0.33),  B = 0.45 s^2 / (s^2 + 0.09),
//   alpha = max(theta_i, theta_r), beta = min(theta_i, theta_r),
// s the roughness (the standard deviation of the facet angle, radians). Written without angles
// (as in Y. Fujii's "A tiny improvement of Oren-Nayar reflectance model" and Filament's notes):
// with L_t = L - n (n.L) and V_t = V - n (n.V) the parts across n, |L_t| = sin(theta_i) and
// |V_t| = sin(theta_r), so
//   cos(phi_i - phi_r) sin(alpha) tan(beta) = (L_t . V_t) / max(n.L, n.V)
//                                          = (L.V - (n.L)(n.V)) / max(n.L, n.V),
// which needs no acos, no sine from a cosine and no normalisation of L_t, V_t (ill-conditioned
// where L or V is along n). The division is safe: the model is called where n.L > 0. A back face
// seen from behind (n.V < 0) keeps the formula (max(n.L, n.V) = n.L there).
// Bound: n.L (A + B t) <= A + B <= 1.45 per unit kd T (n.L t <= sin^2 alpha or sin beta <= 1).
//@param roughness 0 1.5
//@bound 1.45

real3 model(ModelInput in) {
  const real s2 = (real)(in.p[0] * in.p[0]);
  const real A = (real)(1) - (real)(0.5) * s2 / (s2 + (real)(0.33));
  const real B = (real)(0.45) * s2 / (s2 + (real)(0.09));
  const real t = rmax(dot3(in.L, in.V) - in.nL * in.nV, (real)(0)) / rmax(in.nL, in.nV);
  return scale3(in.kdT, in.nL * (A + B * t));
}
