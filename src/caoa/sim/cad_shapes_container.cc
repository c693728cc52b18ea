#include "caoa/sim/cad_shapes_internal.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace caoa::cad_shapes {

// Bathtubs (02808440): built-in tubs with an off-centre basin, a wall flange and a faucet deck
// (asymmetric); freestanding oval tubs with a rolled rim on claw feet or a plinth, either
// centred (2-fold) or with an off-centre basin and a floor-standing filler (asymmetric).
namespace {

void AddFaucet(float x, float rim_y, float toward_basin, ModelBuilder* b) {
  const Points spout = RoundedPath({{x, rim_y - 0.01f, 0.0f},
                                    {x, rim_y + 0.14f, 0.0f},
                                    {x + toward_basin * 0.12f, rim_y + 0.14f, 0.0f},
                                    {x + toward_basin * 0.14f, rim_y + 0.1f, 0.0f}},
                                   0.04f, 3);
  b->Add(Tube(spout, 0.012f, kRodSides));
  for (float z : {-0.09f, 0.09f}) b->Add(Cylinder({x, rim_y - 0.01f, z}, 0.018f, 0.07f, kRodSides));
}

}  // namespace

GeneratedShape GenerateBathtub(Rng* rng) {
  ModelBuilder b("bathtub");
  const int kind = ChooseIndex(rng, {0.5, 0.24, 0.26});  // Built-in, centred, off-centre.
  const float hl = 0.5f * Uniform(rng, 1.4, 1.8), hw = 0.5f * Uniform(rng, 0.68, 0.85);
  const float height = Uniform(rng, 0.45, 0.62);
  const float end = rng->Bernoulli(0.5) ? 1.0f : -1.0f;  // The faucet's end.
  if (kind == 0) {
    b.Tag("built_in");
    const float side_rim = Uniform(rng, 0.06, 0.1);
    const float wide_rim = Uniform(rng, 0.14, 0.22), narrow_rim = Uniform(rng, 0.05, 0.08);
    ContainerSpec spec;
    spec.bottom = spec.top = {hl, hw, 0.01f};
    spec.height = height;
    spec.cavity_top = {hl - 0.5f * (wide_rim + narrow_rim), hw - side_rim,
                       Uniform(rng, 0.12, 0.25)};
    spec.cavity_bottom = spec.cavity_top.Inset(Uniform(rng, 0.06, 0.12));
    spec.floor_y = Uniform(rng, 0.08, 0.15);
    spec.cavity_offset_x = -end * 0.5f * (wide_rim - narrow_rim);
    b.Add(OpenContainer(spec, kCornerSides));
    // Tiled flanges along the alcove's walls (back and both ends) and an apron panel in front.
    const float flange = height + Uniform(rng, 0.03, 0.1);
    b.Add(BoxFromTo(-hl, hl, height - 0.001f, flange, hw - 0.03f, hw));
    b.AddMirrored(BoxFromTo(hl - 0.03f, hl, height - 0.001f, flange, -hw, hw - 0.029f));
    b.Add(BoxFromTo(-hl, hl, 0.0f, height - 0.015f, -hw - 0.025f, -hw + 0.002f));
    AddFaucet(end * (hl - 0.5f * wide_rim), height, -end, &b);
    return b.Finish();
  }
  const bool centred = kind == 1;
  b.Tag(centred ? "freestanding" : "freestanding_offset");
  const RoundedRect top{hl, hw, hw * Uniform(rng, 0.5, 0.95)};
  const float foot_height = rng->Bernoulli(0.5) ? Uniform(rng, 0.06, 0.14) : 0.0f;
  ContainerSpec spec;
  spec.top = top;
  spec.bottom = top.Inset(Uniform(rng, 0.04, 0.12));
  spec.height = height - foot_height;
  spec.lip = Uniform(rng, 0.01, 0.025);
  spec.lip_height = 0.03f;
  spec.cavity_top = top.Inset(Uniform(rng, 0.03, 0.05));
  spec.cavity_bottom = spec.cavity_top.Inset(Uniform(rng, 0.08, 0.15));
  spec.floor_y = Uniform(rng, 0.05, 0.12);
  spec.cavity_offset_x = centred ? 0.0f : end * Uniform(rng, 0.05, 0.1);
  TriangleMesh tub = OpenContainer(spec, kRoundSides);
  TransformPart(Eigen::Matrix3f::Identity(), {0.0f, foot_height, 0.0f}, &tub);
  b.Add(tub);
  if (foot_height > 0.0f) {  // Claw feet under the corners, as half-turn pairs.
    const float fx = spec.bottom.half_x - 0.12f, fz = spec.bottom.half_z - 0.08f;
    for (float sx : {-1.0f, 1.0f}) {
      b.AddWithHalfTurn(
          Lathe({{0.025f, 0.0f}, {0.045f, 0.5f * foot_height}, {0.03f, foot_height + 0.02f}},
                kRodSides, false, sx * fx, fz));
    }
    b.Tag("claw_feet");
  } else {
    b.Tag("plinth");
  }
  if (centred) {
    b.SetSymmetry(Symmetry::kRotate2);
  } else {  // A floor-standing filler at the far end of the off-centre basin.
    const float x = -end * (hl + 0.08f), y = height + 0.12f;
    b.Add(Tube(RoundedPath({{x, 0.0f, 0.0f},
                            {x, y, 0.0f},
                            {x + end * 0.25f, y, 0.0f},
                            {x + end * 0.27f, y - 0.05f, 0.0f}},
                           0.05f, 3),
               0.016f, kRodSides));
    b.Add(Cylinder({x, 0.0f, 0.0f}, 0.06f, 0.015f, kRoundSides));
  }
  return b.Finish();
}

// ----------------------------------------------------------------------------------------------
// Containers shared by trash bins and boxes/baskets: round, rectangular or square, tapered,
// open or lidded, with side handles, or with a hinged lid standing open (asymmetric).
namespace {

// Oval: a stadium (a rectangle with fully rounded ends), 2-fold and clearly not 4-fold.
enum class ContainerShape { kRound, kRect, kSquare, kOval };
constexpr const char* kContainerShapeNames[] = {"round", "rectangular", "square", "oval"};

struct ContainerModel {
  ContainerShape shape;
  float height, half_x, half_z, taper, wall;
  float lip = 0.0f;
};

RoundedRect ContainerTopOutline(const ContainerModel& c, float corner_radius) {
  if (c.shape == ContainerShape::kRound) return RoundedRect::Circle(c.half_x);
  if (c.shape == ContainerShape::kOval) return {c.half_x, c.half_z, c.half_z};
  return {c.half_x, c.half_z, std::min(corner_radius, 0.9f * std::min(c.half_x, c.half_z))};
}

int ContainerSides(const ContainerModel& c) {
  switch (c.shape) {
    case ContainerShape::kRound:
      return kSmoothSides;
    case ContainerShape::kOval:
      return kRoundSides;
    default:
      return kCornerSides;
  }
}

// The container body; returns the top outline (without lip).
RoundedRect AddContainerBody(const ContainerModel& c, float corner_radius, Rng* rng,
                             ModelBuilder* b) {
  const RoundedRect top = ContainerTopOutline(c, corner_radius);
  ContainerSpec spec = ThinWalledContainer(top.Scaled(c.taper), top, c.height, c.wall,
                                           std::max(0.008f, 2.0f * c.wall));
  if (c.lip > 0.0f) {
    spec.lip = c.lip;
    spec.lip_height = Uniform(rng, 0.01, 0.03);
  }
  b->Add(OpenContainer(spec, ContainerSides(c)));
  return top;
}

// A flat or domed lid sitting on the rim (rotation-symmetric whenever the body is).
void AddContainerLid(const ContainerModel& c, const RoundedRect& top, Rng* rng, ModelBuilder* b) {
  const RoundedRect lid = top.Inset(-(c.lip + 0.003f));
  const float thickness = Uniform(rng, 0.01, 0.025);
  const bool dome = c.shape == ContainerShape::kRound && rng->Bernoulli(0.5);
  if (dome) {
    const float r = lid.half_x, rise = r * Uniform(rng, 0.2, 0.5);
    std::vector<std::pair<float, float>> profile = {{r, c.height}};
    for (int i = 0; i <= 4; ++i) {
      const float a = 0.5f * kPi * i / 5.0f;
      profile.push_back({r * std::cos(a), c.height + thickness + rise * std::sin(a)});
    }
    b->Add(Lathe(profile, kSmoothSides));
    b->Tag("dome_lid");
  } else {
    b->Add(Slab(lid, c.height - 0.002f, c.height + thickness, ContainerSides(c), 0.3f * thickness));
    b->Tag("flat_lid");
  }
}

// Two handles at +-X (one and its exact half turn), just outside the wall at 80% of the height.
TriangleMesh SideHandlePair(const ContainerModel& c) {
  const float y = 0.8f * c.height;
  const float wall_x = c.half_x * (c.taper + (1.0f - c.taper) * 0.8f) - 0.004f;
  const float span = std::min(0.1f, 0.6f * c.half_z), out = 0.045f;
  const Points corners = {
      {wall_x, y, -span}, {wall_x + out, y, -span}, {wall_x + out, y, span}, {wall_x, y, span}};
  TriangleMesh pair = Tube(RoundedPath(corners, 0.015f, 3), 0.012f, kRodSides);
  pair.Append(RotatedY180(pair));
  return pair;
}

// A lid hinged at the back (+Z) standing open, and a foot pedal at the front.
void AddOpenLidAndPedal(const ContainerModel& c, const RoundedRect& top, bool pedal, Rng* rng,
                        ModelBuilder* b) {
  const RoundedRect lid_outline = top.Inset(-(c.lip + 0.003f));
  const float thickness = Uniform(rng, 0.01, 0.02);
  TriangleMesh lid =
      Slab(lid_outline, 0.0f, thickness, ContainerSides(c), 0.0f, 0.0f, -lid_outline.half_z);
  // Rotating about X by a positive angle lifts the front edge (z < 0) up.
  TransformPart(RotationX(Uniform(rng, 0.5, 1.45)), {0.0f, c.height, lid_outline.half_z}, &lid);
  b->Add(lid);
  b->Add(BoxFromTo(-0.3f * c.half_x, 0.3f * c.half_x, c.height - 0.03f, c.height + 0.01f,
                   c.half_z - 0.005f, c.half_z + 0.02f));
  b->Tag("open_lid");
  if (pedal) {
    const float z = -c.half_z * c.taper;
    b->Add(BoxFromTo(-0.06f, 0.06f, 0.01f, 0.035f, z - 0.07f, z + 0.01f));
    b->Tag("pedal");
  }
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// Trash bins (02747177) and boxes / baskets ("box", synset 02801938 basket) are containers of a
// shape with a feature; each kind states the symmetry that its shape and feature guarantee.
// Real bins are mostly 2-fold (rectangular), often rotation-invariant (round), rarely asymmetric
// (an open hinged lid) or 4-fold (square); real baskets are lower and wider, mostly 2-fold.
namespace {

enum class ContainerFeature {
  kOpen,
  kLid,
  kSideHandles,
  kFourHandles,
  kArchHandle,
  kOpenLid,
  kOpenLidAndPedal
};

struct ContainerKind {
  ContainerShape shape;
  ContainerFeature feature;
  Symmetry symmetry;
  double weight;
};

// Size ranges of a container category (metres).
struct ContainerRanges {
  double min_height, max_height, min_half_x, max_half_x;
  double min_taper, min_wall, max_wall, lip_probability, max_lip, max_corner;
};

void AddContainerFeature(const ContainerModel& c, const RoundedRect& top, ContainerFeature feature,
                         Rng* rng, ModelBuilder* b) {
  switch (feature) {
    case ContainerFeature::kOpen:
      b->Tag("open");
      return;
    case ContainerFeature::kLid:
      AddContainerLid(c, top, rng, b);
      return;
    case ContainerFeature::kSideHandles:
      b->Add(SideHandlePair(c));
      b->Tag("side_handles");
      return;
    case ContainerFeature::kFourHandles: {  // The +-X pair and its quarter turn.
      const TriangleMesh pair = SideHandlePair(c);
      b->Add(pair);
      b->Add(RotatedY90(pair));
      b->Tag("four_handles");
      return;
    }
    case ContainerFeature::kArchHandle: {  // From -X over the top to +X: a half and its turn.
      const float r = c.half_x - 0.5f * c.wall, rise = Uniform(rng, 0.12, 0.25);
      Points half_arch;
      for (int i = 0; i <= 6; ++i) {
        const float a = 0.5f * kPi * i / 6.0f;
        half_arch.emplace_back(r * std::sin(a), c.height - 0.03f + rise * std::cos(a), 0.0f);
      }
      b->AddWithHalfTurn(Tube(half_arch, 0.012f, kRodSides));
      b->Tag("arch_handle");
      return;
    }
    case ContainerFeature::kOpenLid:
    case ContainerFeature::kOpenLidAndPedal:
      AddOpenLidAndPedal(c, top, feature == ContainerFeature::kOpenLidAndPedal, rng, b);
      return;
  }
}

GeneratedShape GenerateContainer(const std::string& category,
                                 const std::vector<ContainerKind>& kinds, const ContainerRanges& r,
                                 Rng* rng) {
  ModelBuilder b(category);
  std::vector<double> weights;
  for (const ContainerKind& kind : kinds) weights.push_back(kind.weight);
  const ContainerKind& kind = kinds[ChooseWeighted(rng, weights)];
  ContainerModel c;
  c.shape = kind.shape;
  c.height = Uniform(rng, r.min_height, r.max_height);
  c.half_x = Uniform(rng, r.min_half_x, r.max_half_x);
  const bool elongated = c.shape == ContainerShape::kRect || c.shape == ContainerShape::kOval;
  c.half_z = elongated ? c.half_x * Uniform(rng, 0.55, 0.8) : c.half_x;
  c.taper = rng->Bernoulli(0.6) ? Uniform(rng, r.min_taper, 0.95) : 1.0f;
  c.wall = Uniform(rng, r.min_wall, r.max_wall);
  c.lip = rng->Bernoulli(r.lip_probability) ? Uniform(rng, 0.004, r.max_lip) : 0.0f;
  b.Tag(kContainerShapeNames[static_cast<int>(c.shape)]);
  if (c.taper < 1.0f) b.Tag("tapered");
  const RoundedRect top = AddContainerBody(c, Uniform(rng, 0.01, r.max_corner), rng, &b);
  AddContainerFeature(c, top, kind.feature, rng, &b);
  b.SetSymmetry(kind.symmetry);
  return b.Finish();
}

}  // namespace

GeneratedShape GenerateTrashBin(Rng* rng) {
  using S = ContainerShape;
  using F = ContainerFeature;
  static const std::vector<ContainerKind> kinds = {
      {S::kRound, F::kOpen, Symmetry::kRotateInf, 0.14},
      {S::kRound, F::kLid, Symmetry::kRotateInf, 0.06},
      {S::kOval, F::kOpen, Symmetry::kRotate2, 0.08},
      {S::kRect, F::kOpen, Symmetry::kRotate2, 0.32},
      {S::kRect, F::kLid, Symmetry::kRotate2, 0.12},
      {S::kRect, F::kSideHandles, Symmetry::kRotate2, 0.1},
      {S::kSquare, F::kOpen, Symmetry::kRotate4, 0.04},
      {S::kRound, F::kOpenLidAndPedal, Symmetry::kNone, 0.07},
      {S::kRect, F::kOpenLidAndPedal, Symmetry::kNone, 0.07},
  };
  return GenerateContainer("trashbin", kinds,
                           {0.3, 0.75, 0.12, 0.24, 0.72, 0.004, 0.01, 0.5, 0.012, 0.06}, rng);
}

GeneratedShape GenerateBox(Rng* rng) {
  using S = ContainerShape;
  using F = ContainerFeature;
  static const std::vector<ContainerKind> kinds = {
      {S::kRect, F::kOpen, Symmetry::kRotate2, 0.35},
      {S::kRect, F::kSideHandles, Symmetry::kRotate2, 0.14},
      {S::kRect, F::kLid, Symmetry::kRotate2, 0.1},
      {S::kSquare, F::kOpen, Symmetry::kRotate4, 0.08},
      {S::kSquare, F::kFourHandles, Symmetry::kRotate4, 0.06},
      {S::kRound, F::kOpen, Symmetry::kRotateInf, 0.08},
      {S::kOval, F::kArchHandle, Symmetry::kRotate2, 0.08},
      {S::kRect, F::kOpenLid, Symmetry::kNone, 0.11},
  };
  return GenerateContainer("box", kinds,
                           {0.15, 0.4, 0.15, 0.3, 0.75, 0.005, 0.012, 0.4, 0.01, 0.05}, rng);
}

// ----------------------------------------------------------------------------------------------
// Bags (02773838): backpacks with straps at the back and a front pocket, messenger bags with a
// front flap and a shoulder strap, totes with a front pocket. Always asymmetric.
GeneratedShape GenerateBag(Rng* rng) {
  ModelBuilder b("bag");
  const int kind = ChooseIndex(rng, {0.6, 0.25, 0.15});
  static const char* kNames[] = {"backpack", "messenger", "tote"};
  b.Tag(kNames[kind]);
  if (kind == 0) {
    const float hw = 0.5f * Uniform(rng, 0.26, 0.36), height = Uniform(rng, 0.38, 0.52);
    const float hd = 0.5f * Uniform(rng, 0.14, 0.24);
    const RoundedRect body{hw, hd, 0.6f * hd};
    b.Add(Loft({{body.Inset(0.02f), 0.0f},
                {body, 0.03f},
                {body.Scaled(0.96f), 0.75f * height},
                {body.Inset(0.3f * hd), 0.93f * height},
                {body.Inset(0.55f * hd), height}},
               kCornerSides));
    const float pocket_d = Uniform(rng, 0.04, 0.08);
    b.Add(Slab({0.75f * hw, 0.5f * pocket_d + 0.01f, 0.02f}, 0.03f,
               Uniform(rng, 0.4, 0.55) * height, kCornerSides, 0.015f, 0.0f,
               -hd - 0.5f * pocket_d + 0.01f));
    const float sx = Uniform(rng, 0.05, 0.09);
    for (float side : {-1.0f, 1.0f}) {
      const float x = side * sx;
      b.Add(Tube(RoundedPath({{x, 0.85f * height, hd - 0.01f},
                              {x, 0.7f * height, hd + 0.05f},
                              {x, 0.25f * height, hd + 0.05f},
                              {x, 0.05f * height, hd - 0.01f}},
                             0.06f, 3),
                 0.012f, kRodSides));
    }
    b.Add(Tube(RoundedPath({{-0.04f, height - 0.02f, 0.2f * hd},
                            {-0.04f, height + 0.04f, 0.2f * hd},
                            {0.04f, height + 0.04f, 0.2f * hd},
                            {0.04f, height - 0.02f, 0.2f * hd}},
                           0.02f, 3),
               0.007f, kRodSides));
    return b.Finish();
  }
  if (kind == 1) {
    const float hw = 0.5f * Uniform(rng, 0.32, 0.45), height = Uniform(rng, 0.25, 0.35);
    const float hd = 0.5f * Uniform(rng, 0.08, 0.14);
    b.Add(Slab({hw, hd, 0.03f}, 0.0f, height, kCornerSides, 0.015f));
    // The flap covers the top and hangs down over the front.
    const float flap_bottom = height * Uniform(rng, 0.3, 0.55);
    b.Add(BoxFromTo(-hw - 0.005f, hw + 0.005f, height - 0.002f, height + 0.008f, -hd - 0.01f, hd));
    b.Add(BoxFromTo(-hw - 0.005f, hw + 0.005f, flap_bottom, height + 0.008f, -hd - 0.012f,
                    -hd + 0.002f));
    for (float side : {-1.0f, 1.0f}) {
      const float x = side * 0.5f * hw;
      b.Add(BoxFromTo(x - 0.02f, x + 0.02f, flap_bottom - 0.03f, flap_bottom + 0.04f, -hd - 0.02f,
                      -hd - 0.008f));
    }
    const float rise = Uniform(rng, 0.25, 0.45);
    Points strap;
    for (int i = 0; i <= 8; ++i) {
      const float a = kPi * i / 8.0f;
      strap.emplace_back(-hw * std::cos(a), 0.7f * height + rise * std::sin(a), 0.0f);
    }
    b.Add(Tube(strap, 0.01f, kRodSides));
    return b.Finish();
  }
  const float hw = 0.5f * Uniform(rng, 0.3, 0.42), height = Uniform(rng, 0.3, 0.42);
  const float hd = 0.5f * Uniform(rng, 0.1, 0.18);
  ContainerSpec spec =
      ThinWalledContainer({0.85f * hw, hd, 0.02f}, {hw, 0.8f * hd, 0.02f}, height, 0.004f, 0.01f);
  b.Add(OpenContainer(spec, kCornerSides));
  for (float z : {-0.8f * hd, 0.8f * hd}) {
    Points handle;
    for (int i = 0; i <= 6; ++i) {
      const float a = kPi * i / 6.0f;
      handle.emplace_back(-0.45f * hw * std::cos(a), height - 0.02f + 0.18f * std::sin(a), z);
    }
    b.Add(Tube(handle, 0.008f, kRodSides));
  }
  b.Add(BoxFromTo(-0.6f * hw, 0.6f * hw, 0.05f, 0.55f * height, -hd - 0.02f, -0.85f * hd));
  return b.Finish();
}

}  // namespace caoa::cad_shapes
