// The Beckmann highlight of model.cl without its cancellation: 1 - c is t = |n - H|^2 / 2 (for
// unit n and H: no cancellation, n - H is exact in float where they are close), and
// 1 - c^2 = t (2 - t). The exponent's error is then H's direction error (a few 6e-8 radians)
// times 2 theta / m^2: 4e-6 of S at theta = m = 0.03, a fifth of the harness's bound.
//@param roughness 0.02 0.5
//@bound 2

real3 model(ModelInput in) {
  const real m2 = (real)(in.p[0] * in.p[0]);
  const real3 H = normalize3(add3(in.L, in.V));
  const real3 d = sub3(in.n, H);
  const real t = rmin((real)(0.5) * dot3(d, d), (real)(1));
  const real c = (real)(1) - t;
  const mask lit = (c > (real)(0)) & (in.nV > (real)(0));
  const real cc = choose(lit, c * c, (real)(1));
  const real sin2 = t * ((real)(2) - t);
  const real S = exp(-(sin2 / cc) / m2) / (cc * cc);
  return add3(scale3(in.kdT, in.nL), scale3(in.ks, choose(lit, S * in.nL, (real)(0))));
}
