// Blinn-Phong (J. F. Blinn, "Models of light reflection for computer synthesized pictures",
// SIGGRAPH 1977) as a custom model, computed as clshade's built-in "blinn-phong" computes it:
//   kd T n.L + ks max(n.H, 0)^s,  H = (L + V) / |L + V|,  S = 0 where L + V = 0, 0^0 = 1.
// max(n.H, 0)^s is (c^2)^(s/2) with c^2 = (n.W)^2 / |W|^2, W = L + V: no square root. An odd s
// takes one more factor c = n.W / |W|. The shininess is an integer parameter, so the power is a
// loop over its bits: a branch on a parameter (the same for every lane), which the specialised
// kernel unrolls with the parameter as a constant. Repeated squaring multiplies the relative
// error of c^2 (a few float roundings) by s / 2 at most: 128 times at s = 256, 1e-5, under the
// harness's 2e-5, hence the range.
//@param shininess 0 256 int
//@bound 2

real3 model(ModelInput in) {
  const real3 W = add3(in.L, in.V);
  const real w2 = dot3(W, W);
  const real nW = dot3(in.n, W);
  const mask has_h = w2 > (real)(0);
  const real safe_w2 = choose(has_h, w2, (real)(1));
  const real c2 = rmin(nW * nW / safe_w2, (real)(1));
  const int s = (int)(in.p[0]);
  real p = (real)(1), b = c2;
  for (int e = s >> 1; e != 0; e >>= 1) {
    if (e & 1) p = p * b;
    b = b * b;
  }
  if (s & 1) p = p * (nW * rsqrt(safe_w2));
  // max(n.H, 0)^s is 0 where n.H <= 0 (except 0^0 = 1), and S = 0 without a halfway vector.
  const real S = s == 0 ? choose(has_h, (real)(1), (real)(0)) : choose(has_h & (nW > (real)(0)), p, (real)(0));
  return add3(scale3(in.kdT, in.nL), scale3(in.ks, S));
}
