#include "caoa/sim/cad_shapes_internal.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace caoa::cad_shapes {

// Chairs (03001627): four legs, swivel base with a five-spoke star, sled runners or a pedestal;
// solid, padded, vertically slatted or ladder backs; with or without arms. A few backless stools
// with four identical legs are 4-fold symmetric, as in the real data.
namespace {

enum class ChairBase { kLegs, kSwivel, kSled, kPedestal };
enum class ChairBack { kSolid, kPadded, kSlatted, kLadder };

struct ChairFrame {
  float seat_width, seat_depth, seat_bottom, seat_top;
  float back_height, back_thickness, back_tilt;
  ChairBase base;
};

// Each base returns a detail tag for the variant.
std::string AddFourLegBase(const ChairFrame& c, Rng* rng, ModelBuilder* b) {
  const LegStyle style = RandomLegStyle(rng, 0.025, 0.05, 0.04);
  const float inset = Uniform(rng, 0.015, 0.045) + 0.5f * style.thickness;
  const float lx = 0.5f * c.seat_width - inset, lz = 0.5f * c.seat_depth - inset;
  const float top = c.seat_bottom + 0.005f;
  for (float sx : {-1.0f, 1.0f}) {
    for (float sz : {-1.0f, 1.0f}) b->Add(Leg(sx * lx, sz * lz, top, style));
  }
  if (rng->Bernoulli(0.35)) {  // Side stretchers and a front rung.
    const float y = Uniform(rng, 0.1, 0.2), r = 0.5f * Uniform(rng, 0.014, 0.022);
    for (float sx : {-1.0f, 1.0f}) b->Add(Rod({sx * lx, y, -lz}, {sx * lx, y, lz}, r, kRodSides));
    b->Add(Rod({-lx, y + 0.04f, -lz}, {lx, y + 0.04f, -lz}, r, kRodSides));
  }
  return style.round ? "round_legs" : "square_legs";
}

std::string AddSwivelBase(const ChairFrame& c, Rng* rng, ModelBuilder* b) {
  const float radius = Uniform(rng, 0.26, 0.33), hub_y = Uniform(rng, 0.08, 0.11);
  const bool casters = rng->Bernoulli(0.8);
  const float foot_y = casters ? 0.065f : 0.03f;
  b->Add(Cylinder({0, hub_y - 0.03f, 0}, 0.045f, 0.05f, kRoundSides));
  b->Add(Cylinder({0, hub_y, 0}, Uniform(rng, 0.02, 0.03), c.seat_bottom - 0.04f - hub_y,
                  kRoundSides));
  b->Add(BoxFromTo(-0.1f, 0.1f, c.seat_bottom - 0.05f, c.seat_bottom + 0.002f, -0.12f, 0.1f));
  for (int k = 0; k < 5; ++k) {  // A spoke points to the front (-Z).
    const float angle = -0.5f * kPi + 2.0f * kPi * k / 5.0f;
    const Vector3f dir(std::cos(angle), 0.0f, std::sin(angle));
    const Vector3f tip = radius * dir + Vector3f(0, foot_y, 0);
    b->Add(Rod(Vector3f(0, hub_y, 0), tip, 0.018f, kRodSides));
    if (casters) {
      const Vector3f side(-dir.z(), 0.0f, dir.x());
      const Vector3f wheel = tip + Vector3f(0, -0.04f, 0) + 0.02f * dir;
      b->Add(Rod(wheel - 0.012f * side, wheel + 0.012f * side, 0.025f, kRodSides));
      b->Add(Rod(tip, wheel, 0.008f, kRodSides));
    }
  }
  return casters ? "casters" : "glides";
}

std::string AddSledBase(const ChairFrame& c, Rng* rng, ModelBuilder* b) {
  const float r = Uniform(rng, 0.009, 0.014), x = 0.5f * c.seat_width - 0.02f;
  const float hd = 0.5f * c.seat_depth;
  for (float sx : {-1.0f, 1.0f}) {
    const Points corners = {{sx * x, c.seat_bottom, -hd + 0.05f},
                            {sx * x, r, -hd - 0.02f},
                            {sx * x, r, hd - 0.02f},
                            {sx * x, c.seat_bottom, hd - 0.1f}};
    b->Add(Tube(RoundedPath(corners, 0.06f, 4), r, kRodSides));
  }
  return "tubular";
}

std::string AddPedestalBase(const ChairFrame& c, Rng* rng, ModelBuilder* b) {
  const float foot = Uniform(rng, 0.2, 0.28);
  const bool disc = rng->Bernoulli(0.5);
  if (disc) {
    b->Add(Slab(RoundedRect::Circle(foot), 0.0f, Uniform(rng, 0.02, 0.04), kRoundSides, 0.008f));
  } else {  // A tulip foot flaring into the column.
    b->Add(Lathe({{foot, 0.0f}, {foot, 0.012f}, {0.6f * foot, 0.04f}, {0.2f * foot, 0.12f}},
                 kRoundSides));
  }
  b->Add(Cylinder({0, 0.02f, 0}, Uniform(rng, 0.025, 0.05), c.seat_bottom - 0.015f, kRoundSides));
  return disc ? "disc_foot" : "tulip_foot";
}

// Back parts in the back's own frame: x across, y up from the seat, thickness along z.
TriangleMesh BuildChairBack(const ChairFrame& c, ChairBack style, Rng* rng) {
  TriangleMesh back;
  const float width = c.seat_width * Uniform(rng, 0.82, 1.0), hw = 0.5f * width;
  const float h = c.back_height, t = c.back_thickness;
  const auto post = [&](float x0, float x1, float y0, float y1) {
    back.Append(BoxFromTo(x0, x1, y0, y1, -0.5f * t, 0.5f * t));
  };
  switch (style) {
    case ChairBack::kSolid:
    case ChairBack::kPadded: {
      const bool padded = style == ChairBack::kPadded;
      const float gap = rng->Bernoulli(0.5) ? Uniform(rng, 0.03, 0.1) : 0.0f;
      const float corner = Uniform(rng, 0.01, padded ? 0.14 : 0.1);
      back.Append(PanelXY({0, 0.5f * (gap + h), 0}, hw, 0.5f * (h - gap),
                          std::min(corner, 0.45f * (h - gap)), t, kCornerSides,
                          padded ? 0.35f * t : 0.0f));
      if (gap > 0.0f) {  // Uprights carry a raised back.
        for (float sx : {-1.0f, 1.0f}) {
          const float x = sx * (hw - 0.06f);
          post(x - 0.015f, x + 0.015f, -0.01f, gap + 0.05f);
        }
      }
      break;
    }
    case ChairBack::kSlatted: {
      const float pw = Uniform(rng, 0.025, 0.045), rail = Uniform(rng, 0.05, 0.11);
      post(-hw, -hw + pw, -0.01f, h);
      post(hw - pw, hw, -0.01f, h);
      post(-hw + pw, hw - pw, h - rail, h);
      const float bottom = Uniform(rng, 0.0, 0.08);
      if (bottom > 0.02f) post(-hw + pw, hw - pw, bottom, bottom + 0.03f);
      const int slats = rng->UniformInt(3, 7);
      const float slat_w = Uniform(rng, 0.015, 0.04);
      const float span = width - 2 * pw;
      for (int i = 0; i < slats; ++i) {
        const float x = -hw + pw + span * (i + 0.5f) / slats;
        back.Append(BoxFromTo(x - 0.5f * slat_w, x + 0.5f * slat_w, bottom, h - rail + 0.005f,
                              -0.3f * t, 0.3f * t));
      }
      break;
    }
    case ChairBack::kLadder: {
      const float pw = Uniform(rng, 0.025, 0.045);
      post(-hw, -hw + pw, -0.01f, h);
      post(hw - pw, hw, -0.01f, h);
      const int rails = rng->UniformInt(2, 4);
      const float rail_h = Uniform(rng, 0.04, 0.08);
      for (int i = 0; i < rails; ++i) {
        const float y = h - rail_h - i * (0.7f * h - rail_h) / std::max(1, rails - 1);
        post(-hw + pw - 0.002f, hw - pw + 0.002f, y, y + rail_h);
      }
      break;
    }
  }
  return back;
}

void AddChairArms(const ChairFrame& c, Rng* rng, ModelBuilder* b) {
  // Arms stay below the top of the back.
  const float arm_top =
      std::min(c.seat_top + Uniform(rng, 0.17, 0.26), c.seat_top + c.back_height - 0.08f);
  const float arm_w = Uniform(rng, 0.04, 0.08), hd = 0.5f * c.seat_depth;
  const float x0 = 0.5f * c.seat_width - 0.01f, front = -hd + Uniform(rng, 0.0, 0.07);
  if (c.base == ChairBase::kSled) {  // Tubular arms continuing the sled's look.
    const float r = 0.012f, x = x0 + 0.5f * arm_w;
    const Points corners = {{x, c.seat_top - 0.02f, hd - 0.08f},
                            {x, arm_top, hd - 0.08f},
                            {x, arm_top, front},
                            {x, c.seat_bottom, front}};
    b->AddMirrored(Tube(RoundedPath(corners, 0.05f, 3), r, kRodSides));
    return;
  }
  TriangleMesh arm =
      BoxFromTo(x0, x0 + arm_w, arm_top - 0.03f, arm_top, front, hd - c.back_thickness);
  const bool front_post = c.base == ChairBase::kLegs;
  const float post_z = front_post ? front + 0.03f : 0.5f * (front + hd - c.back_thickness);
  const float xc = x0 + 0.5f * arm_w;
  arm.Append(BoxFromTo(xc - 0.015f, xc + 0.015f, c.seat_bottom, arm_top - 0.01f, post_z - 0.02f,
                       post_z + 0.02f));
  b->AddMirrored(arm);
}

// A backless stool: square or round seat on four identical legs, optionally with a foot ring.
GeneratedShape GenerateStool(Rng* rng) {
  ModelBuilder b("chair");
  b.Tag("stool");
  const bool round = rng->Bernoulli(0.5);
  b.Tag(round ? "round" : "square");
  const float half = Uniform(rng, 0.15, 0.21), height = Uniform(rng, 0.45, 0.78);
  const float thickness = Uniform(rng, 0.03, 0.06);
  const RoundedRect seat =
      round ? RoundedRect::Circle(half) : RoundedRect{half, half, Uniform(rng, 0.005, 0.05)};
  b.Add(Slab(seat, height - thickness, height, kRoundSides, Uniform(rng, 0.0, 0.012)));
  const LegStyle style = RandomLegStyle(rng, 0.025, 0.045, 0.06);
  const float a = (round ? 0.62f : 0.78f) * half;
  b.AddWithQuarterTurns(Leg(a, a, height - thickness + 0.005f, style));
  if (height > 0.6f && rng->Bernoulli(0.7)) {  // Foot rest: four identical rungs.
    const float y = Uniform(rng, 0.2, 0.32), r = 0.009f;
    const float reach = a + style.splay * (1.0f - y / height);  // Where the legs are at y.
    b.AddWithQuarterTurns(Rod({-reach, y, reach}, {reach, y, reach}, r, kRodSides));
    b.Tag("footrest");
  }
  b.SetSymmetry(Symmetry::kRotate4);
  return b.Finish();
}

}  // namespace

GeneratedShape GenerateChair(Rng* rng) {
  if (rng->Bernoulli(0.04)) return GenerateStool(rng);
  ModelBuilder b("chair");
  ChairFrame c;
  c.base = static_cast<ChairBase>(ChooseIndex(rng, {0.5, 0.3, 0.12, 0.08}));
  const ChairBack back = static_cast<ChairBack>(ChooseIndex(
      rng, c.base == ChairBase::kSwivel ? std::initializer_list<double>{0.3, 0.6, 0.05, 0.05}
                                        : std::initializer_list<double>{0.35, 0.15, 0.3, 0.2}));
  const bool arms = rng->Bernoulli(c.base == ChairBase::kSwivel ? 0.55 : 0.3);
  c.seat_width = Uniform(rng, 0.4, 0.6);
  c.seat_depth = Uniform(rng, 0.4, 0.56);
  const float seat_height = Uniform(rng, 0.4, 0.5), seat_thickness = Uniform(rng, 0.03, 0.09);
  c.seat_bottom = seat_height - seat_thickness;
  c.seat_top = seat_height;
  c.back_height = Uniform(rng, 0.3, 0.55);
  c.back_thickness =
      back == ChairBack::kPadded ? Uniform(rng, 0.05, 0.1) : Uniform(rng, 0.02, 0.045);
  c.back_tilt = Uniform(rng, 0.0, 0.25);

  const RoundedRect seat{0.5f * c.seat_width, 0.5f * c.seat_depth,
                         Uniform(rng, 0.005, std::min(0.1f, 0.3f * c.seat_depth))};
  b.Add(Slab(seat, c.seat_bottom, seat_height, kCornerSides,
             back == ChairBack::kPadded ? 0.012f : 0.0f));
  const bool cushion = rng->Bernoulli(0.3);
  if (cushion) {
    c.seat_top += Uniform(rng, 0.03, 0.06);
    b.Add(Slab(seat.Inset(0.012f), seat_height - 0.002f, c.seat_top, kCornerSides, 0.015f));
  }
  static const char* kBaseNames[] = {"legs", "swivel", "sled", "pedestal"};
  static const char* kBackNames[] = {"solid", "padded", "slatted", "ladder"};
  b.Tag(arms ? "arms" : "no_arms");
  b.Tag(kBaseNames[static_cast<int>(c.base)]);
  b.Tag(kBackNames[static_cast<int>(back)]);
  switch (c.base) {
    case ChairBase::kLegs:
      b.Tag(AddFourLegBase(c, rng, &b));
      break;
    case ChairBase::kSwivel:
      b.Tag(AddSwivelBase(c, rng, &b));
      break;
    case ChairBase::kSled:
      b.Tag(AddSledBase(c, rng, &b));
      break;
    case ChairBase::kPedestal:
      b.Tag(AddPedestalBase(c, rng, &b));
      break;
  }
  if (cushion) b.Tag("cushion");
  TriangleMesh back_mesh = BuildChairBack(c, back, rng);
  // The back leans backwards (towards +Z) about its bottom edge at the seat's back.
  TransformPart(RotationX(c.back_tilt),
                {0.0f, c.seat_top - 0.01f, 0.5f * c.seat_depth - 0.5f * c.back_thickness},
                &back_mesh);
  b.Add(back_mesh);
  if (arms) AddChairArms(c, rng, &b);
  return b.Finish();
}

}  // namespace caoa::cad_shapes
