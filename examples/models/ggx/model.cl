// GGX microfacet specular with Smith's height-correlated visibility, in the form of Filament's
// "Physically Based Rendering in Filament" (R. Guy, M. Agopian; google.github.io/filament,
// sections 4.4.1 to 4.4.3), over a Lambert diffuse term as clshade writes it (kd T n.L):
//   D = a^2 / (pi ((n.H)^2 (a^2 - 1) + 1)^2)                    (Walter et al. 2007, GGX)
//   Vis = 0.5 / (n.L sqrt((n.V)^2 (1 - a^2) + a^2) + n.V sqrt((n.L)^2 (1 - a^2) + a^2))
//                                                               (Heitz 2014, height-correlated)
//   F = f0 + (1 - f0) (1 - V.H)^5, f0 = ks                      (Schlick 1994)
//   colour = kd T n.L + D Vis F n.L
// with a = roughness^2 (the "perceptual" roughness squared, as Filament takes it). D is written
// as Filament's D_GGX writes it: 1 - (n.H)^2 as |n x H|^2 (Lagrange's identity), which keeps it
// accurate near the peak where n.H is close to 1 and 1 - (n.H)^2 would cancel:
//   D = (a / (|n x H|^2 + (n.H a)^2))^2 / pi.
// V.H is |L + V| / 2 (equal for unit L, V, accurate where L and V nearly oppose). The specular
// term is 0 where n.V <= 0 (a back face seen from behind) and where L + V = 0 (no H).
// The harness bound of D's error near the peak is about u / a relative (H's direction is float's):
// roughness from 0.2 (a = 0.04) keeps it at 2e-6.
//@param roughness 0.2 1

real3 model(ModelInput in) {
  const real a = (real)(in.p[0] * in.p[0]);
  const real a2 = a * a;
  const real3 W = add3(in.L, in.V);
  const real w2 = dot3(W, W);
  const mask spec_on = (w2 > (real)(1e-30)) & (in.nV > (real)(0));
  const real inv_w = (real)(1) / sqrt(choose(spec_on, w2, (real)(1)));
  const real3 H = scale3(W, inv_w);
  const real nH = dot3(in.n, H);
  const real3 nxH = cross3(in.n, H);
  const real k = a / (dot3(nxH, nxH) + rsqr(nH * a));
  const real D = k * k * ((real)(1) / R_PI);
  const real nV = rmax(in.nV, (real)(0));
  const real ggx_v = in.nL * sqrt(nV * nV * ((real)(1) - a2) + a2);
  const real ggx_l = nV * sqrt(in.nL * in.nL * ((real)(1) - a2) + a2);
  const real vis = (real)(0.5) / (ggx_v + ggx_l);
  const real vh = (real)(0.5) * w2 * inv_w;  // V.H = |L + V| / 2
  const real f = rpow(rsaturate((real)(1) - vh), (real)(5));
  const real spec = choose(spec_on & (nH > (real)(0)), D * vis * in.nL, (real)(0));
  const real3 F = add3(scale3(in.ks, (real)(1) - f), splat3(f));
  return add3(scale3(in.kdT, in.nL), scale3(F, spec));
}
