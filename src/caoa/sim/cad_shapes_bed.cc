#include "caoa/sim/cad_shapes_internal.h"

#include <algorithm>
#include <cmath>

namespace caoa::cad_shapes {

// Beds (02818832): single, double and king sizes; platform or legged frames; solid, padded or
// slatted headboards (or none), optional footboards, pillows at the head (+Z) and blankets
// towards the foot. A plain mattress on a base is 2-fold; everything else is asymmetric.
namespace {

TriangleMesh Headboard(float half_width, float height, float z0, float thickness, int style,
                       Rng* rng) {
  switch (style) {
    case 0:
      return BoxFromTo(-half_width, half_width, 0.0f, height, z0, z0 + thickness);
    case 1:
      return PanelXY({0.0f, 0.5f * height, z0 + 0.5f * thickness}, half_width, 0.5f * height,
                     Uniform(rng, 0.02, 0.15), thickness, kCornerSides, 0.3f * thickness);
    default: {
      TriangleMesh slatted;
      const float post = 0.05f;
      for (float sx : {-1.0f, 1.0f}) {
        slatted.Append(
            BoxFromTo(sx * half_width, sx * (half_width - post), 0.0f, height, z0, z0 + thickness));
      }
      slatted.Append(BoxFromTo(-half_width + post, half_width - post, height - 0.08f,
                               height - 0.01f, z0, z0 + thickness));
      const int slats = static_cast<int>(2 * half_width / 0.15f);
      for (int i = 1; i < slats; ++i) {
        const float x = -half_width + 2 * half_width * i / slats;
        slatted.Append(BoxFromTo(x - 0.02f, x + 0.02f, 0.25f, height - 0.05f, z0 + 0.2f * thickness,
                                 z0 + 0.8f * thickness));
      }
      return slatted;
    }
  }
}

}  // namespace

GeneratedShape GenerateBed(Rng* rng) {
  ModelBuilder b("bed");
  const int size = ChooseIndex(rng, {0.35, 0.45, 0.2});
  const float width = size == 0   ? Uniform(rng, 0.9, 1.05)
                      : size == 1 ? Uniform(rng, 1.35, 1.65)
                                  : Uniform(rng, 1.8, 2.0);
  const float hw = 0.5f * width, hl = 0.5f * Uniform(rng, 1.95, 2.2);
  static const char* kSizes[] = {"single", "double", "king"};
  b.Tag(kSizes[size]);
  const bool platform = rng->Bernoulli(0.45);
  const float base_top = Uniform(rng, 0.25, 0.42);
  if (platform) {
    b.Add(BoxFromTo(-hw, hw, 0.0f, base_top, -hl, hl));
    b.Tag("platform");
  } else {
    const float leg = base_top - Uniform(rng, 0.1, 0.2);
    b.Add(BoxFromTo(-hw, hw, leg, base_top, -hl, hl));
    const LegStyle style = RandomLegStyle(rng, 0.05, 0.08, 0.0);
    b.AddWithHalfTurn(Leg(hw - 0.05f, hl - 0.05f, leg + 0.01f, style));
    b.AddWithHalfTurn(Leg(-(hw - 0.05f), hl - 0.05f, leg + 0.01f, style));
    b.Tag("legs");
  }
  const float mattress_top = base_top + Uniform(rng, 0.18, 0.3);
  b.Add(
      Slab({hw - 0.02f, hl - 0.02f, 0.05f}, base_top - 0.005f, mattress_top, kCornerSides, 0.04f));

  // A bed without a headboard is a plain mattress on its base (2-fold); only single and double
  // beds, because a king-size mattress is nearly square.
  const bool headboard = size == 2 || rng->Bernoulli(0.95);
  const bool plain = !headboard;
  if (headboard) {
    const int style = ChooseIndex(rng, {0.4, 0.4, 0.2});
    const float thickness = Uniform(rng, 0.04, 0.1);
    const float half = hw + Uniform(rng, 0.0, 0.04), head_height = Uniform(rng, 0.95, 1.3);
    b.Add(Headboard(half, head_height, hl - 0.001f, thickness, style, rng));
    static const char* kStyles[] = {"panel_headboard", "padded_headboard", "slatted_headboard"};
    b.Tag(kStyles[style]);
    if (rng->Bernoulli(0.25)) {  // Clearly lower than the headboard.
      const float foot_height = Uniform(rng, 0.4, std::min(0.65f, head_height - 0.35f));
      b.Add(Headboard(half, foot_height, -hl - thickness + 0.001f, thickness,
                      style == 2 ? 0 : style, rng));
      b.Tag("footboard");
    }
  } else {
    b.Tag("no_headboard");
  }
  if (plain) {
    b.SetSymmetry(Symmetry::kRotate2);
    return b.Finish();
  }
  if (rng->Bernoulli(0.85)) {  // Pillows at the head end.
    const int count = width > 1.2f ? 2 : 1;
    const float px = (width - 0.12f) / count, pz = Uniform(rng, 0.3, 0.42);
    const float thickness = Uniform(rng, 0.1, 0.16);
    for (int i = 0; i < count; ++i) {
      b.Add(Slab({0.5f * px - 0.02f, 0.5f * pz, 0.06f}, mattress_top - 0.01f,
                 mattress_top + thickness, kCornerSides, 0.45f * thickness,
                 -hw + 0.06f + (i + 0.5f) * px, hl - 0.06f - 0.5f * pz));
    }
    b.Tag(std::to_string(count) + "_pillows");
  }
  if (rng->Bernoulli(0.5)) {  // A blanket from the foot end, draping over the sides.
    const float end = hl * Uniform(rng, 0.1, 0.5), drape = Uniform(rng, 0.12, 0.25);
    const float top = mattress_top + 0.02f;
    b.Add(BoxFromTo(-hw - 0.03f, hw + 0.03f, top - 0.025f, top, -hl - 0.03f, end));
    b.AddMirrored(BoxFromTo(hw + 0.01f, hw + 0.03f, top - drape, top - 0.01f, -hl - 0.03f, end));
    b.Add(BoxFromTo(-hw - 0.03f, hw + 0.03f, top - drape, top - 0.01f, -hl - 0.03f, -hl - 0.01f));
    b.Tag("blanket");
  }
  return b.Finish();
}

}  // namespace caoa::cad_shapes
