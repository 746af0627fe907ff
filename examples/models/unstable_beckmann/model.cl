// A Beckmann highlight (P. Beckmann and A. Spizzichino 1963; the D of Cook and Torrance 1982),
// S = exp(-tan^2(theta) / m^2) / cos^4(theta) with cos(theta) = n.H, written the textbook way:
//   sin^2 = 1 - c * c
// which cancels where the highlight is decided: near its peak c = n.H is close to 1, its float
// rounding (about 6e-8) is an absolute error of 1 - c^2, and the exponent's error is that over
// m^2: 1.3e-4 of S at m = 0.03. `clshade test-model scene.json` fails on it; fixed.cl forms
// 1 - c^2 without the cancellation and passes.
//@param roughness 0.02 0.5
//@bound 2

real3 model(ModelInput in) {
  const real m2 = (real)(in.p[0] * in.p[0]);
  const real3 H = normalize3(add3(in.L, in.V));
  const real c = dot3(in.n, H);
  const mask lit = (c > (real)(0)) & (in.nV > (real)(0));
  const real cc = choose(lit, c * c, (real)(1));
  const real sin2 = (real)(1) - c * c;  // the cancellation
  const real S = exp(-(sin2 / cc) / m2) / (cc * cc);
  return add3(scale3(in.kdT, in.nL), scale3(in.ks, choose(lit, S * in.nL, (real)(0))));
}
