#include "caoa/sim/cad_shapes_internal.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace caoa::cad_shapes {

// Displays (03211117): monitors on a neck and foot, TVs on two feet or a pedestal, wall-mounted
// panels with a bracket, and deep CRT monitors; aspect ratios 16:9, 16:10, 4:3 and 21:9, with a
// back housing and tilt. Always asymmetric (front screen, back housing and stand).
namespace {

// The panel in its own frame: centred at the origin, screen facing -Z.
TriangleMesh DisplayPanel(float width, float height, float thickness, bool housing, Rng* rng) {
  TriangleMesh panel =
      PanelXY({0, 0, 0}, 0.5f * width, 0.5f * height, 0.006f, thickness, kCornerSides);
  const float bezel = Uniform(rng, 0.005, 0.025);
  panel.Append(BoxFromTo(-0.5f * width + bezel, 0.5f * width - bezel, -0.5f * height + bezel,
                         0.5f * height - bezel, -0.5f * thickness - 0.0015f,
                         -0.5f * thickness + 0.001f));
  if (housing) {
    const float hx = width * Uniform(rng, 0.25, 0.4), hy = height * Uniform(rng, 0.25, 0.4);
    panel.Append(BoxFromTo(-hx, hx, -hy, hy, 0.5f * thickness - 0.001f,
                           0.5f * thickness + Uniform(rng, 0.02, 0.07)));
  }
  return panel;
}

}  // namespace

GeneratedShape GenerateDisplay(Rng* rng) {
  ModelBuilder b("display");
  const int kind = ChooseIndex(rng, {0.5, 0.15, 0.15, 0.12, 0.08});
  static const char* kNames[] = {"monitor", "tv_feet", "tv_pedestal", "wall_mounted", "crt"};
  b.Tag(kNames[kind]);
  const double aspects[] = {16.0 / 9.0, 16.0 / 10.0, 4.0 / 3.0, 21.0 / 9.0};
  const double aspect = kind == 4 ? 4.0 / 3.0 : aspects[ChooseIndex(rng, {0.6, 0.25, 0.1, 0.05})];
  const float diagonal = kind == 0   ? Uniform(rng, 0.45, 0.8)
                         : kind == 4 ? Uniform(rng, 0.35, 0.5)
                                     : Uniform(rng, 0.8, 1.5);
  const float width = static_cast<float>(diagonal * aspect / std::sqrt(1.0 + aspect * aspect));
  const float height = static_cast<float>(diagonal / std::sqrt(1.0 + aspect * aspect));
  if (kind == 4) {  // CRT: a bezel box and a tapered tube housing behind it, on a small foot.
    const float depth = Uniform(rng, 0.3, 0.45), y = 0.5f * height + 0.06f;
    b.Add(BoxFromTo(-0.5f * width, 0.5f * width, y - 0.5f * height, y + 0.5f * height, -0.03f,
                    0.03f));
    TriangleMesh tube = Loft({{{0.48f * width, 0.48f * height, 0.02f}, 0.0f},
                              {{0.3f * width, 0.28f * height, 0.03f}, depth}},
                             kCornerSides);
    // (x, y, z) -> (-x, z, y): the loft axis becomes +Z (backwards), the outline's z becomes y.
    Eigen::Matrix3f to_back;
    to_back << -1, 0, 0, 0, 0, 1, 0, 1, 0;
    TransformPart(to_back, {0.0f, y, 0.02f}, &tube);
    b.Add(tube);
    b.Add(BoxFromTo(-0.15f * width, 0.15f * width, 0.0f, y - 0.5f * height + 0.005f, -0.05f,
                    0.5f * depth));
    return b.Finish();
  }
  const bool tv = kind == 1 || kind == 2;
  const float thickness = kind == 0 ? Uniform(rng, 0.012, 0.03) : Uniform(rng, 0.025, 0.06);
  // TVs and wall panels always carry their electronics in a housing at the back.
  const bool housing = kind != 0 || rng->Bernoulli(0.7);
  TriangleMesh panel = DisplayPanel(width, height, thickness, housing, rng);
  const float back_z = 0.5f * thickness + (housing ? 0.02f : 0.0f);
  if (kind == 3) {  // Wall bracket behind the panel.
    panel.Append(BoxFromTo(-0.2f * width, 0.2f * width, -0.2f * height, 0.2f * height,
                           back_z - 0.01f, back_z + Uniform(rng, 0.03, 0.07)));
    TransformPart(Eigen::Matrix3f::Identity(), {0.0f, 0.5f * height, 0.0f}, &panel);
    b.Add(panel);
    return b.Finish();
  }
  const float lift = tv ? Uniform(rng, 0.04, 0.1) : Uniform(rng, 0.05, 0.15);
  const float center_y = lift + 0.5f * height;
  TransformPart(RotationX(Uniform(rng, -0.03, tv ? 0.03 : 0.15)), {0.0f, center_y, 0.0f}, &panel);
  b.Add(panel);
  if (kind == 1) {  // Two feet near the ends.
    // The feet reach further forward than backward, to keep the set from tipping over.
    const float x = 0.5f * width * Uniform(rng, 0.6, 0.85);
    const float front = Uniform(rng, 0.1, 0.18), back = Uniform(rng, 0.02, 0.06);
    for (float sx : {-1.0f, 1.0f}) {
      b.Add(BoxFromTo(sx * x - 0.02f, sx * x + 0.02f, 0.0f, 0.012f, -front, back));
      b.Add(BoxFromTo(sx * x - 0.012f, sx * x + 0.012f, 0.0f, lift + 0.06f, -0.01f, 0.01f));
    }
    return b.Finish();
  }
  // A neck behind the panel on a foot (rectangular, round or for TVs a wide plate).
  const float neck_z = back_z + 0.012f, neck_w = Uniform(rng, 0.02, 0.05);
  b.Add(BoxFromTo(-neck_w, neck_w, 0.01f, center_y + 0.05f, neck_z - 0.012f, neck_z + 0.012f));
  const float foot_z = neck_z - Uniform(rng, 0.0, 0.07);
  if (!tv && rng->Bernoulli(0.4)) {
    b.Add(Slab(RoundedRect::Circle(Uniform(rng, 0.09, 0.13)), 0.0f, 0.015f, kRoundSides, 0.004f,
               0.0f, foot_z));
    b.Tag("round_foot");
  } else {
    const float fx = tv ? 0.5f * width * Uniform(rng, 0.3, 0.45) : Uniform(rng, 0.09, 0.14);
    const float fz = Uniform(rng, 0.07, 0.12);
    b.Add(Slab({fx, fz, 0.01f}, 0.0f, 0.015f, kCornerSides, 0.004f, 0.0f, foot_z));
    b.Tag("plate_foot");
  }
  return b.Finish();
}

// ----------------------------------------------------------------------------------------------
// Lamps (03636649): round table and floor lamps (rotation-invariant), square (4-fold) and
// rectangular (2-fold) shades on matching bases, and desk lamps with a jointed arm (asymmetric).
GeneratedShape GenerateLamp(Rng* rng) {
  ModelBuilder b("lamp");
  const int kind = ChooseIndex(rng, {0.45, 0.2, 0.12, 0.13, 0.1});
  static const char* kNames[] = {"table", "floor", "square", "rectangular", "desk_arm"};
  b.Tag(kNames[kind]);
  if (kind == 4) {
    const float base_r = Uniform(rng, 0.07, 0.11);
    b.Add(Slab(RoundedRect::Circle(base_r), 0.0f, Uniform(rng, 0.015, 0.03), kRoundSides, 0.005f));
    const float elbow_y = Uniform(rng, 0.3, 0.45), reach = Uniform(rng, 0.25, 0.4);
    const Vector3f foot(0.0f, 0.02f, 0.03f), elbow(0.0f, elbow_y, 0.12f);
    const Vector3f head(0.0f, elbow_y + Uniform(rng, -0.05, 0.1), 0.12f - reach);
    b.Add(Tube({foot, elbow, head}, 0.008f, kRodSides));
    // The head: a shade opening downwards, tilted to face down and forward (-Z).
    const float r = Uniform(rng, 0.05, 0.08);
    TriangleMesh shade = ShadeShell(RoundedRect::Circle(r), RoundedRect::Circle(0.35f * r), -0.1f,
                                    0.0f, 0.003f, kRoundSides);
    TransformPart(RotationX(-Uniform(rng, 0.2, 0.6)), head, &shade);
    b.Add(shade);
    return b.Finish();
  }
  const bool round = kind <= 1;
  const float height = kind == 1 ? Uniform(rng, 1.3, 1.8) : Uniform(rng, 0.35, 0.7);
  const float shade_h = kind == 1 ? Uniform(rng, 0.2, 0.35) : Uniform(rng, 0.15, 0.3);
  const float shade_r = kind == 1 ? Uniform(rng, 0.15, 0.25) : Uniform(rng, 0.11, 0.22);
  const float aspect = kind == 3 ? Uniform(rng, 0.55, 0.8) : 1.0f;
  const float top_scale = Uniform(rng, 0.55, 1.0);
  const int sides = round ? kSmoothSides : kCornerSides;
  const RoundedRect shade_bottom =
      round ? RoundedRect::Circle(shade_r) : RoundedRect{shade_r, shade_r * aspect, 0.01f};
  const float shade_y = height - shade_h;
  b.Add(ShadeShell(shade_bottom, shade_bottom.Scaled(top_scale), shade_y, height, 0.004f, sides));
  // Base: a disc or a vase-like body for round lamps, a block for square and rectangular ones.
  const float base_r = round ? shade_r * Uniform(rng, 0.4, 0.75) : shade_r * Uniform(rng, 0.4, 0.6);
  float stem_bottom = 0.0f;
  if (round && kind == 0 && rng->Bernoulli(0.5)) {
    const float body_h = Uniform(rng, 0.4, 0.8) * shade_y;
    std::vector<std::pair<float, float>> profile;
    for (int i = 0; i <= 6; ++i) {
      const float t = i / 6.0f;
      profile.push_back(
          {base_r * (0.55f + 0.45f * std::sin(kPi * (0.15f + 0.85f * t))), body_h * t});
    }
    b.Add(Lathe(profile, kSmoothSides));
    stem_bottom = body_h - 0.01f;
    b.Tag("vase_base");
  } else {
    const float base_t = Uniform(rng, 0.02, 0.05);
    const RoundedRect base =
        round ? RoundedRect::Circle(base_r) : RoundedRect{base_r, base_r * aspect, 0.005f};
    b.Add(Slab(base, 0.0f, base_t, sides, 0.3f * base_t));
    stem_bottom = base_t - 0.002f;
  }
  const float stem_r = Uniform(rng, 0.008, 0.02);
  b.Add(Cylinder({0.0f, stem_bottom, 0.0f}, stem_r, shade_y + 0.6f * shade_h - stem_bottom,
                 kRoundSides));
  b.Add(Sphere({0.0f, shade_y + 0.6f * shade_h + 0.03f, 0.0f}, 0.035f, kRoundSides));
  b.SetSymmetry(round ? Symmetry::kRotateInf : kind == 2 ? Symmetry::kRotate4 : Symmetry::kRotate2);
  return b.Finish();
}

// ----------------------------------------------------------------------------------------------
// Printers (04004475): laser printers with a paper cassette and a raised output bay, inkjets
// with a rear paper support and a front output tray, and multifunction printers with a scanner,
// a document feeder and a tilted control panel.
GeneratedShape GeneratePrinter(Rng* rng) {
  ModelBuilder b("printer");
  const int kind = ChooseIndex(rng, {0.4, 0.35, 0.25});
  static const char* kNames[] = {"laser", "inkjet", "multifunction"};
  b.Tag(kNames[kind]);
  const float hw = 0.5f * Uniform(rng, 0.38, 0.55), hd = 0.5f * Uniform(rng, 0.32, 0.5);
  const float height = kind == 0   ? Uniform(rng, 0.22, 0.38)
                       : kind == 1 ? Uniform(rng, 0.14, 0.22)
                                   : Uniform(rng, 0.35, 0.5);
  b.Add(Slab({hw, hd, Uniform(rng, 0.005, 0.04)}, 0.0f, height, kCornerSides, 0.008f));
  // Control panel at the front right, tilted up towards the user.
  TriangleMesh panel = BoxFromTo(-0.08f, 0.08f, -0.01f, 0.012f, -0.05f, 0.05f);
  TransformPart(RotationX(-0.4f), {0.55f * hw, height, -hd + 0.03f}, &panel);
  b.Add(panel);
  if (kind == 0) {
    b.Add(BoxFromTo(-hw + 0.01f, hw - 0.01f, 0.01f, Uniform(rng, 0.07, 0.11), -hd - 0.012f,
                    -hd + 0.01f));
    const float bay = Uniform(rng, 0.03, 0.06);
    b.Add(BoxFromTo(-hw + 0.02f, hw - 0.02f, height - 0.01f, height + bay, hd * 0.1f, hd - 0.01f));
    TriangleMesh tray = BoxFromTo(-0.6f * hw, 0.6f * hw, 0.0f, 0.006f, -0.5f * hd, 0.0f);
    TransformPart(RotationX(0.15f), {0.0f, height + 0.003f, 0.1f * hd}, &tray);
    b.Add(tray);
  } else if (kind == 1) {
    // Paper support rising at the back, output tray sticking out at the front.
    TriangleMesh support =
        BoxFromTo(-0.8f * hw, 0.8f * hw, 0.0f, Uniform(rng, 0.15, 0.25), -0.003f, 0.003f);
    TransformPart(RotationX(Uniform(rng, 0.2, 0.45)), {0.0f, height - 0.01f, hd - 0.03f}, &support);
    b.Add(support);
    b.Add(
        BoxFromTo(-0.7f * hw, 0.7f * hw, 0.04f, 0.05f, -hd - Uniform(rng, 0.08, 0.2), -hd + 0.01f));
  } else {
    const float lid = Uniform(rng, 0.02, 0.04);
    b.Add(BoxFromTo(-hw, hw, height - 0.001f, height + lid, -hd + 0.1f, hd));
    const float feeder = Uniform(rng, 0.05, 0.09);
    b.Add(BoxFromTo(-hw + 0.02f, -hw + 0.6f * 2 * hw, height + lid - 0.001f, height + lid + feeder,
                    0.2f * hd, hd));
    TriangleMesh input = BoxFromTo(-0.5f * hw, 0.5f * hw, 0.0f, 0.005f, 0.0f, 0.6f * hd);
    TransformPart(RotationX(-0.35f), {-0.2f * hw, height + lid + feeder, 0.3f * hd}, &input);
    b.Add(input);
    b.Add(BoxFromTo(-hw + 0.01f, hw - 0.01f, 0.01f, 0.12f, -hd - 0.012f, -hd + 0.01f));
  }
  return b.Finish();
}

// ----------------------------------------------------------------------------------------------
// Washers (04554684): front loaders with a round door (seal ring and glass), top loaders with a
// lid and a raised console at the back, and stacked washer-dryer pairs.
namespace {

// A round door centred at (0, y) on the front face z = face_z: a ring and a glass dome.
void AddRoundDoor(float y, float face_z, float radius, ModelBuilder* b) {
  TriangleMesh ring = Torus({0, 0, 0}, radius, 0.035f, kRoundSides, kRodSides);
  TriangleMesh glass =
      Lathe({{radius - 0.01f, 0.0f}, {radius * 0.8f, 0.04f}, {radius * 0.4f, 0.06f}}, kRoundSides);
  // (x, y, z) -> (x, z, -y): the door's axis (Y) turns to face the front (-Z).
  Eigen::Matrix3f face_front;
  face_front << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  TransformPart(face_front, {0.0f, y, face_z - 0.02f}, &ring);
  TransformPart(face_front, {0.0f, y, face_z - 0.005f}, &glass);
  b->Add(ring);
  b->Add(glass);
}

// A front-loading unit from y0 to y1 with its control strip at the top.
void AddFrontLoader(float hw, float hd, float y0, float y1, Rng* rng, ModelBuilder* b) {
  b->Add(BoxFromTo(-hw, hw, y0, y1, -hd, hd));
  const float strip = Uniform(rng, 0.08, 0.14);
  const float door_r = std::min(0.42f * (y1 - y0 - strip), 0.8f * hw);
  AddRoundDoor(y0 + 0.47f * (y1 - y0 - strip), -hd, door_r, b);
  b->Add(BoxFromTo(-hw + 0.02f, hw - 0.02f, y1 - strip, y1 - 0.01f, -hd - 0.012f, -hd + 0.001f));
  b->Add(Rod({0.5f * hw, y1 - 0.5f * strip, -hd - 0.01f},
             {0.5f * hw, y1 - 0.5f * strip, -hd - 0.04f}, 0.025f, kRoundSides));
  b->Add(BoxFromTo(-hw + 0.03f, -hw + 0.25f, y1 - strip + 0.01f, y1 - 0.02f, -hd - 0.02f,
                   -hd - 0.008f));
}

}  // namespace

GeneratedShape GenerateWasher(Rng* rng) {
  ModelBuilder b("washer");
  const int kind = ChooseIndex(rng, {0.55, 0.25, 0.2});
  static const char* kNames[] = {"front_loader", "top_loader", "stacked"};
  b.Tag(kNames[kind]);
  const float hw = 0.5f * Uniform(rng, 0.58, 0.7), hd = 0.5f * Uniform(rng, 0.52, 0.7);
  const float unit = Uniform(rng, 0.82, 0.9), feet = 0.02f;
  for (float sx : {-1.0f, 1.0f}) {
    for (float sz : {-1.0f, 1.0f}) {
      b.Add(
          Cylinder({sx * (hw - 0.05f), 0.0f, sz * (hd - 0.05f)}, 0.02f, feet + 0.005f, kRodSides));
    }
  }
  if (kind == 1) {
    b.Add(BoxFromTo(-hw, hw, feet, unit, -hd, hd));
    b.Add(
        BoxFromTo(-hw + 0.03f, hw - 0.03f, unit - 0.001f, unit + 0.015f, -hd + 0.03f, hd - 0.18f));
    const float console = Uniform(rng, 0.12, 0.22), console_depth = Uniform(rng, 0.1, 0.16);
    b.Add(BoxFromTo(-hw, hw, unit - 0.01f, unit + console, hd - console_depth, hd));
    for (float x : {-0.6f * hw, 0.6f * hw}) {
      const float z = hd - console_depth;
      b.Add(Rod({x, unit + 0.5f * console, z + 0.005f}, {x, unit + 0.5f * console, z - 0.03f},
                0.025f, kRoundSides));
    }
    return b.Finish();
  }
  AddFrontLoader(hw, hd, feet, unit, rng, &b);
  if (kind == 2) AddFrontLoader(hw, hd, unit + 0.01f, 2.0f * unit - feet, rng, &b);
  return b.Finish();
}

}  // namespace caoa::cad_shapes
