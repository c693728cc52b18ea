#include "caoa/sim/cad_shapes_internal.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace caoa::cad_shapes {

// Sofas (04256520): straight sofas of one to four seats and L-shaped ones with a chaise, with
// box or rolled arms or none, seat and back cushions, legs or a plinth; a few backless ottomans
// (2-fold).
namespace {

GeneratedShape GenerateOttoman(Rng* rng) {
  ModelBuilder b("sofa");
  b.Tag("ottoman");
  const float width = Uniform(rng, 0.6, 1.3), height = Uniform(rng, 0.36, 0.46);
  const float hw = 0.5f * width, hd = 0.5f * width * Uniform(rng, 0.45, 0.7);
  const float leg = rng->Bernoulli(0.6) ? Uniform(rng, 0.04, 0.12) : 0.0f;
  b.Add(Slab({hw, hd, Uniform(rng, 0.01, 0.08)}, leg, height, kCornerSides,
             Uniform(rng, 0.01, 0.04)));
  if (leg > 0.0f) {
    const LegStyle style = RandomLegStyle(rng, 0.03, 0.05, 0.0);
    b.AddWithHalfTurn(Leg(hw - 0.05f, hd - 0.05f, leg + 0.01f, style));
    b.AddWithHalfTurn(Leg(-(hw - 0.05f), hd - 0.05f, leg + 0.01f, style));
    b.Tag("legs");
  }
  b.SetSymmetry(Symmetry::kRotate2);
  return b.Finish();
}

struct SofaFrame {
  float half_width, inner_half_width, half_depth;
  float base_y, seat_y, cushion_thickness, back_top, back_thickness, cushion_width;
  int seats;
};

void AddSofaCushions(const SofaFrame& f, Rng* rng, ModelBuilder* b) {
  const float seat_depth = 2 * f.half_depth - f.back_thickness;
  for (int i = 0; i < f.seats; ++i) {
    const float x = -f.inner_half_width + (i + 0.5f) * f.cushion_width;
    b->Add(Slab({0.5f * f.cushion_width - 0.004f, 0.5f * seat_depth - 0.01f, 0.04f},
                f.seat_y - f.cushion_thickness, f.seat_y, kCornerSides, 0.03f, x,
                -0.5f * f.back_thickness));
  }
  if (!rng->Bernoulli(0.6)) return;
  b->Tag("back_cushions");
  const float thickness = Uniform(rng, 0.12, 0.2), tilt = Uniform(rng, 0.08, 0.25);
  const float height = f.back_top - f.seat_y + Uniform(rng, -0.06, 0.06);
  for (int i = 0; i < f.seats; ++i) {
    TriangleMesh cushion = PanelXY({0, 0.5f * height, 0}, 0.5f * f.cushion_width - 0.008f,
                                   0.5f * height, 0.05f, thickness, kCornerSides, 0.3f * thickness);
    TransformPart(RotationX(tilt),
                  {-f.inner_half_width + (i + 0.5f) * f.cushion_width, f.seat_y - 0.01f,
                   f.half_depth - f.back_thickness - 0.5f * thickness},
                  &cushion);
    b->Add(cushion);
  }
}

// One arm at x > 0 (box, optionally rolled on top), from the back to the front.
TriangleMesh SofaArm(const SofaFrame& f, float arm_height, bool rolled, float front_z) {
  TriangleMesh arm = BoxFromTo(f.inner_half_width - 0.002f, f.half_width, f.base_y, arm_height,
                               front_z, f.half_depth - 0.5f * f.back_thickness);
  if (rolled) {
    const float arm_width = f.half_width - f.inner_half_width;
    const float x = 0.5f * (f.inner_half_width + f.half_width);
    arm.Append(Rod({x, arm_height, front_z - 0.01f},
                   {x, arm_height, f.half_depth - 0.5f * f.back_thickness}, 0.55f * arm_width,
                   kRoundSides));
  }
  return arm;
}

}  // namespace

GeneratedShape GenerateSofa(Rng* rng) {
  const int kind = ChooseIndex(rng, {0.77, 0.18, 0.05});  // Straight, L-shaped, ottoman.
  if (kind == 2) return GenerateOttoman(rng);
  ModelBuilder b("sofa");
  const bool l_shaped = kind == 1;
  SofaFrame f;
  f.seats = (l_shaped ? 2 : 1) + ChooseIndex(rng, {0.12, 0.3, 0.45, 0.13});
  f.cushion_width = Uniform(rng, 0.5, 0.68);
  const bool arms = rng->Bernoulli(0.85);
  const float arm_width = arms ? Uniform(rng, 0.08, 0.25) : 0.0f;
  f.inner_half_width = 0.5f * f.seats * f.cushion_width;
  f.half_width = f.inner_half_width + arm_width;
  f.half_depth = 0.5f * Uniform(rng, 0.78, 1.0);
  f.seat_y = Uniform(rng, 0.38, 0.46);
  f.cushion_thickness = Uniform(rng, 0.08, 0.16);
  f.back_top = Uniform(rng, 0.68, 0.95);
  f.back_thickness = Uniform(rng, 0.12, 0.25);
  const bool legs = rng->Bernoulli(0.55);
  f.base_y = legs ? Uniform(rng, 0.04, 0.15) : Uniform(rng, 0.0, 0.04);
  b.Tag(l_shaped ? "l_shaped" : "straight");
  b.Tag(std::to_string(f.seats) + "_seats");
  b.Tag(arms ? "arms" : "no_arms");

  const float hd = f.half_depth;
  b.Add(BoxFromTo(-f.inner_half_width, f.inner_half_width, f.base_y,
                  f.seat_y - f.cushion_thickness + 0.002f, -hd, hd - f.back_thickness + 0.002f));
  b.Add(BoxFromTo(-f.half_width, f.half_width, f.base_y, f.back_top, hd - f.back_thickness, hd));
  if (f.base_y > 0.0f && !legs) {  // A recessed plinth.
    b.Add(BoxFromTo(-f.half_width + 0.03f, f.half_width - 0.03f, 0.0f, f.base_y + 0.002f,
                    -hd + 0.03f, hd - 0.03f));
  }
  AddSofaCushions(f, rng, &b);

  // The chaise of an L-shaped sofa extends the seat at one end towards the front (-Z).
  const float side = rng->Bernoulli(0.5) ? 1.0f : -1.0f;
  const float chaise = l_shaped ? Uniform(rng, 0.55, 0.8) : 0.0f;
  if (l_shaped) {
    const float x_in = side * (f.inner_half_width - f.cushion_width);
    const float x_out = side * f.inner_half_width;
    b.Add(BoxFromTo(x_in, x_out, f.base_y, f.seat_y - f.cushion_thickness + 0.002f, -hd - chaise,
                    -hd + 0.002f));
    b.Add(Slab({0.5f * f.cushion_width - 0.004f, 0.5f * chaise - 0.01f, 0.04f},
               f.seat_y - f.cushion_thickness, f.seat_y, kCornerSides, 0.03f, 0.5f * (x_in + x_out),
               -hd - 0.5f * chaise));
    b.Tag(side > 0 ? "chaise_right" : "chaise_left");
  }
  if (arms) {
    const bool rolled = rng->Bernoulli(0.4);
    const float roll = rolled ? 0.55f * arm_width : 0.0f;  // The roll sits on top of the arm.
    const float arm_top =
        std::max(f.seat_y + 0.08f, std::min(Uniform(rng, 0.55, 0.7), f.back_top - 0.1f - roll));
    const TriangleMesh arm = SofaArm(f, arm_top, rolled, -hd);
    // No arm on the chaise's end: its seat runs out into the open.
    if (!l_shaped || side < 0) b.Add(arm);
    if (!l_shaped || side > 0) b.Add(MirroredX(arm));
    b.Tag(rolled ? "rolled_arms" : "box_arms");
  }
  if (legs) {
    const LegStyle style = RandomLegStyle(rng, 0.03, 0.06, 0.0);
    const float lx = f.half_width - 0.05f, lz = hd - 0.05f;
    std::vector<Eigen::Vector2f> feet = {{-lx, -lz}, {lx, -lz}, {-lx, lz}, {lx, lz}};
    if (f.seats >= 3) {
      feet.emplace_back(0.0f, -lz);
      feet.emplace_back(0.0f, lz);
    }
    if (l_shaped) feet.push_back({side * (f.inner_half_width - 0.05f), -hd - chaise + 0.05f});
    for (const Eigen::Vector2f& p : feet) b.Add(Leg(p.x(), p.y(), f.base_y + 0.01f, style));
    b.Tag("legs");
  }
  return b.Finish();
}

}  // namespace caoa::cad_shapes
