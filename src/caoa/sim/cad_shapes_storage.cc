#include "caoa/sim/cad_shapes_internal.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace caoa::cad_shapes {

// Cabinets (02933112): panel carcasses with doors, drawer stacks, drawers over doors, two
// drawer columns or an open top over doors; plinths recessed at the front, legs or no base; top
// slabs with front overhang; bar, knob, edge-pull or no handles. Always asymmetric (the fronts).
namespace {

struct FrontStyle {
  float face_z, thickness, gap;
  Handle handle;
};

// `count` doors side by side, hinged at the outer edges so the handles meet in the middle.
void AddDoorRow(float x0, float x1, float y0, float y1, int count, const FrontStyle& s, Rng* rng,
                ModelBuilder* b) {
  const float step = (x1 - x0) / count;
  for (int i = 0; i < count; ++i) {
    const bool hinge_left = 2 * i + 1 == count ? rng->Bernoulli(0.5) : 2 * i < count;
    AddFront(DoorFront(x0 + i * step, x0 + (i + 1) * step, y0, y1, hinge_left), s.face_z,
             s.thickness, s.gap, s.handle, b);
  }
}

// `count` drawers stacked between y0 and y1; graduated stacks have deeper drawers at the bottom.
void AddDrawerStack(float x0, float x1, float y0, float y1, int count, bool graduated,
                    const FrontStyle& s, ModelBuilder* b) {
  std::vector<float> weights(count, 1.0f);
  if (graduated) {
    for (int i = 0; i < count; ++i) weights[i] = 1.0f + 0.35f * (count - 1 - i);
  }
  float total = 0.0f;
  for (float w : weights) total += w;
  float y = y0;
  for (int i = 0; i < count; ++i) {
    const float next = y + (y1 - y0) * weights[i] / total;
    AddFront(DrawerFront(x0, x1, y, next), s.face_z, s.thickness, s.gap, s.handle, b);
    y = next;
  }
}

int DoorCount(float width, Rng* rng) {
  if (width < 0.55f) return 1;
  if (width < 1.1f) return 2;
  return rng->UniformInt(3, 4);
}

}  // namespace

GeneratedShape GenerateCabinet(Rng* rng) {
  ModelBuilder b("cabinet");
  const bool tall = rng->Bernoulli(0.3);
  const float width = Uniform(rng, 0.4, 1.6), depth = Uniform(rng, 0.35, 0.62);
  const float height = tall ? Uniform(rng, 1.2, 2.0) : Uniform(rng, 0.45, 0.95);
  const float hw = 0.5f * width, hd = 0.5f * depth;
  const int base = ChooseIndex(rng, {0.4, 0.25, 0.35});  // Plinth, legs, none.
  const float base_y = base == 2   ? 0.0f
                       : base == 0 ? Uniform(rng, 0.06, 0.14)
                                   : Uniform(rng, 0.08, 0.2);
  const bool top_slab = rng->Bernoulli(0.5);
  const float top_thickness = Uniform(rng, 0.02, 0.04);
  const float carcass_top = top_slab ? height - top_thickness : height;
  const float panel = Uniform(rng, 0.016, 0.022);
  const int layout = tall ? ChooseIndex(rng, {0.55, 0.2, 0.25, 0.0})
                          : ChooseIndex(rng, {0.35, 0.3, 0.2, width > 0.9f ? 0.15 : 0.0});
  const bool open_compartment = tall && layout == 2;
  if (open_compartment) {  // The open part shows the panels inside.
    AddCarcass(width, depth, base_y, carcass_top, panel, &b);
  } else {
    b.Add(BoxFromTo(-hw, hw, base_y, carcass_top, -hd, hd));
  }
  static const char* kBaseNames[] = {"plinth", "legs", "no_base"};
  b.Tag(tall ? "tall" : "low");
  b.Tag(kBaseNames[base]);
  if (base == 0) AddRecessedPlinth(width, depth, base_y, Uniform(rng, 0.04, 0.08), &b);
  if (base == 1) {
    const LegStyle style = RandomLegStyle(rng, 0.03, 0.05, 0.02);
    for (float sx : {-1.0f, 1.0f}) {
      for (float sz : {-1.0f, 1.0f}) {
        b.Add(Leg(sx * (hw - 0.04f), sz * (hd - 0.04f), base_y + 0.003f, style));
      }
    }
  }
  // Cabinets always have pulls: bars, knobs or edge pulls.
  const Handle handle = static_cast<Handle>(1 + ChooseIndex(rng, {0.55, 0.3, 0.15}));
  const FrontStyle s{-hd, Uniform(rng, 0.016, 0.024), Uniform(rng, 0.003, 0.007), handle};
  if (top_slab) {  // Overhangs the fronts and the sides, flush at the back.
    const float side = Uniform(rng, 0.0, 0.025), front = Uniform(rng, 0.0, 0.03);
    b.Add(BoxFromTo(-hw - side, hw + side, carcass_top - 0.001f, height, -hd - s.thickness - front,
                    hd));
    b.Tag("top_slab");
  }
  if (!tall && rng->Bernoulli(0.3)) {  // A splash board along the back of the top.
    b.Add(BoxFromTo(-hw, hw, height - 0.001f, height + Uniform(rng, 0.05, 0.12), hd - 0.02f, hd));
    b.Tag("upstand");
  }
  const float y0 = base_y, y1 = carcass_top;
  const int doors = DoorCount(width, rng);
  switch (layout) {
    case 0:  // Doors only.
      AddDoorRow(-hw, hw, y0, y1, doors, s, rng, &b);
      b.Tag(std::to_string(doors) + "_doors");
      break;
    case 1: {  // Drawers only, or doors over a bottom drawer when tall.
      if (tall) {
        const float split = y0 + Uniform(rng, 0.2, 0.35);
        AddDrawerStack(-hw, hw, y0, split, 1, false, s, &b);
        AddDoorRow(-hw, hw, split, y1, doors, s, rng, &b);
        b.Tag("doors_over_drawer");
      } else {
        const int count =
            std::clamp(static_cast<int>(std::round((y1 - y0) / Uniform(rng, 0.14, 0.3))), 2, 8);
        AddDrawerStack(-hw, hw, y0, y1, count, rng->Bernoulli(0.4), s, &b);
        b.Tag(std::to_string(count) + "_drawers");
      }
      break;
    }
    case 2: {
      if (tall) {  // An open shelf compartment over doors; its floor is a fixed shelf.
        const float split = y0 + (y1 - y0) * Uniform(rng, 0.45, 0.65);
        AddDoorRow(-hw, hw, y0, split, doors, s, rng, &b);
        b.Add(BoxFromTo(-hw + panel, hw - panel, split - 0.5f * panel, split + 0.5f * panel, -hd,
                        hd - panel));
        const float shelf = 0.5f * (split + y1);
        b.Add(BoxFromTo(-hw + panel, hw - panel, shelf - 0.5f * panel, shelf + 0.5f * panel,
                        -hd + 0.02f, hd - panel));
        b.Tag("open_over_doors");
      } else {  // A row of drawers over doors.
        const float split = y1 - Uniform(rng, 0.12, 0.2);
        AddDoorRow(-hw, hw, y0, split, doors, s, rng, &b);
        const float step = width / doors;
        for (int i = 0; i < doors; ++i) {
          AddFront(DrawerFront(-hw + i * step, -hw + (i + 1) * step, split, y1), s.face_z,
                   s.thickness, s.gap, s.handle, &b);
        }
        b.Tag("drawers_over_doors");
      }
      break;
    }
    case 3: {  // Two drawer columns (a chest).
      const int count = rng->UniformInt(2, 5);
      AddDrawerStack(-hw, 0.0f, y0, y1, count, false, s, &b);
      AddDrawerStack(0.0f, hw, y0, y1, count, false, s, &b);
      b.Tag("drawer_columns");
      break;
    }
  }
  return b.Finish();
}

// ----------------------------------------------------------------------------------------------
// Bookshelves (02871439): closed cases with a back panel (some on a plinth with a crown), open
// cases without a back (2-fold), open frames on four posts, cube grids and leaning ladder
// shelves; two to eight boards, vertical dividers.
namespace {

enum class ShelfKind { kClosed, kClosedPlinth, kOpen, kFrame, kCubes, kLadder };

// Boards at `count` heights between y0 and y1 (exclusive), across x in [-hx, hx].
void AddBoards(float hx, float z0, float z1, float y0, float y1, int count, float t, bool uneven,
               Rng* rng, ModelBuilder* b) {
  for (int i = 1; i <= count; ++i) {
    float y = y0 + (y1 - y0) * i / (count + 1);
    if (uneven) y += Uniform(rng, -0.25, 0.25) * (y1 - y0) / (count + 1);
    b->Add(BoxFromTo(-hx, hx, y - 0.5f * t, y + 0.5f * t, z0, z1));
  }
}

// `count` vertical dividers evenly spaced across [-hx, hx], placed as exact half-turn pairs
// (and one centred divider when the count is odd) so that they never break a 2-fold symmetry.
void AddDividers(float hx, float y0, float y1, float z0, float z1, int count, float t,
                 ModelBuilder* b) {
  for (int i = 1; 2 * i <= count; ++i) {
    const float x = hx - 2 * hx * i / (count + 1);
    const TriangleMesh divider = BoxFromTo(x - 0.5f * t, x + 0.5f * t, y0, y1, z0, z1);
    if (z0 == -z1) {
      b->AddWithHalfTurn(divider);
    } else {
      b->AddMirrored(divider);
    }
  }
  if (count % 2 == 1) b->Add(BoxFromTo(-0.5f * t, 0.5f * t, y0, y1, z0, z1));
}

void BuildLadderShelf(float width, float height, float depth, float t, Rng* rng, ModelBuilder* b) {
  // Two rails lean from the floor at the front against the wall at the back (+Z).
  const float hd = 0.5f * depth, hw = 0.5f * width;
  const float angle = std::atan2(depth, height), length = std::hypot(depth, height);
  const float rail = Uniform(rng, 0.025, 0.045);
  for (float sx : {-1.0f, 1.0f}) {
    b->Add(OrientedBox({sx * (hw - 0.5f * rail), 0.5f * height, 0.0f}, RotationX(angle),
                       {0.5f * rail, 0.5f * length, 0.5f * rail}));
  }
  const int boards = rng->UniformInt(3, 5);
  for (int i = 0; i < boards; ++i) {
    const float y = height * (0.12f + 0.72f * i / (boards - 1));
    const float rail_z = -hd + depth * y / height;  // Where the rails are at height y.
    b->Add(BoxFromTo(-hw + rail, hw - rail, y - 0.5f * t, y + 0.5f * t, rail_z - 0.02f, hd));
  }
  b->Tag(std::to_string(boards) + "_boards");
}

}  // namespace

GeneratedShape GenerateBookshelf(Rng* rng) {
  ModelBuilder b("bookshelf");
  const ShelfKind kind =
      static_cast<ShelfKind>(ChooseIndex(rng, {0.5, 0.12, 0.1, 0.08, 0.14, 0.06}));
  const float width = Uniform(rng, 0.45, 1.4), height = Uniform(rng, 0.6, 2.1);
  const float depth = Uniform(rng, 0.22, 0.42), t = Uniform(rng, 0.015, 0.03);
  const float hw = 0.5f * width, hd = 0.5f * depth;
  static const char* kNames[] = {"closed", "closed_plinth", "open", "frame", "cubes", "ladder"};
  b.Tag(kNames[static_cast<int>(kind)]);
  if (kind == ShelfKind::kLadder) {
    BuildLadderShelf(width, height, depth, t, rng, &b);
    return b.Finish();
  }
  const int boards =
      std::clamp(static_cast<int>(std::round(height / Uniform(rng, 0.28, 0.4))) - 1, 1, 7);
  const bool uneven = rng->Bernoulli(0.3);
  const int dividers = width > 0.9f && rng->Bernoulli(0.5) ? rng->UniformInt(1, 2) : 0;
  switch (kind) {
    case ShelfKind::kClosed:
    case ShelfKind::kClosedPlinth: {
      const float plinth = kind == ShelfKind::kClosedPlinth ? Uniform(rng, 0.06, 0.12) : 0.0f;
      const float crown = kind == ShelfKind::kClosedPlinth ? Uniform(rng, 0.03, 0.06) : 0.0f;
      AddCarcass(width, depth, plinth, height - crown, t, &b);
      if (plinth > 0.0f) {
        AddRecessedPlinth(width, depth, plinth, Uniform(rng, 0.02, 0.05), &b);
        b.Add(
            BoxFromTo(-hw - 0.02f, hw + 0.02f, height - crown - 0.001f, height, -hd - 0.025f, hd));
      }
      AddBoards(hw - t, -hd + 0.01f, hd - t, plinth + t, height - crown - t, boards, t, uneven, rng,
                &b);
      AddDividers(hw - t, plinth + t, height - crown - t, -hd + 0.01f, hd - t, dividers, t, &b);
      break;
    }
    case ShelfKind::kOpen: {  // Sides, top and bottom, no back: everything centred in z.
      b.AddWithHalfTurn(BoxFromTo(hw - t, hw, 0.0f, height, -hd, hd));
      b.Add(BoxFromTo(-hw + t, hw - t, 0.0f, t, -hd, hd));
      b.Add(BoxFromTo(-hw + t, hw - t, height - t, height, -hd, hd));
      AddBoards(hw - t, -hd, hd, t, height - t, boards, t, uneven, rng, &b);
      AddDividers(hw - t, t, height - t, -hd, hd, dividers, t, &b);
      b.SetSymmetry(Symmetry::kRotate2);
      break;
    }
    case ShelfKind::kFrame: {  // Four corner posts carrying the boards.
      const float post = Uniform(rng, 0.02, 0.04);
      b.AddWithHalfTurn(BoxFromTo(hw - post, hw, 0.0f, height, hd - post, hd));
      b.AddWithHalfTurn(BoxFromTo(-hw, -hw + post, 0.0f, height, hd - post, hd));
      for (int i = 0; i <= boards; ++i) {  // From just above the floor to the very top.
        const float y = 0.08f + (height - 0.08f - 0.5f * t) * i / boards;
        b.Add(BoxFromTo(-hw + 0.001f, hw - 0.001f, y - 0.5f * t, y + 0.5f * t, -hd + 0.001f,
                        hd - 0.001f));
      }
      if (rng->Bernoulli(0.4)) {  // A back panel between the rear posts.
        b.Add(BoxFromTo(-hw + post, hw - post, 0.05f, height, hd - 0.012f, hd - 0.002f));
        b.Tag("back_panel");
      } else {
        b.SetSymmetry(Symmetry::kRotate2);
      }
      break;
    }
    case ShelfKind::kCubes: {  // A grid of equal cubbies.
      const int rows = std::clamp(static_cast<int>(std::round(height / 0.36f)), 1, 6);
      const int cols = std::clamp(static_cast<int>(std::round(width / 0.36f)), 1, 4);
      const bool back = rng->Bernoulli(0.7);
      if (back) {
        AddCarcass(width, depth, 0.0f, height, t, &b);
      } else {
        b.AddWithHalfTurn(BoxFromTo(hw - t, hw, 0.0f, height, -hd, hd));
        b.Add(BoxFromTo(-hw + t, hw - t, 0.0f, t, -hd, hd));
        b.Add(BoxFromTo(-hw + t, hw - t, height - t, height, -hd, hd));
        b.SetSymmetry(Symmetry::kRotate2);
      }
      const float z1 = back ? hd - t : hd;
      AddBoards(hw - t, -hd, z1, t, height - t, rows - 1, t, false, rng, &b);
      AddDividers(hw - t, t, height - t, -hd, z1, cols - 1, t, &b);
      b.Tag(back ? "back" : "no_back");
      b.Tag(std::to_string(rows) + "x" + std::to_string(cols));
      return b.Finish();
    }
    case ShelfKind::kLadder:
      break;
  }
  b.Tag(std::to_string(boards) + "_boards");
  if (dividers > 0) b.Tag(std::to_string(dividers) + "_dividers");
  return b.Finish();
}

// ----------------------------------------------------------------------------------------------
// File cabinets (03337140): vertical files, lateral files and mobile pedestals on casters,
// drawer fronts with bar, edge or recessed pulls and label holders.
GeneratedShape GenerateFileCabinet(Rng* rng) {
  ModelBuilder b("file_cabinet");
  const int kind = ChooseIndex(rng, {0.55, 0.25, 0.2});
  static const char* kNames[] = {"vertical", "lateral", "mobile_pedestal"};
  b.Tag(kNames[kind]);
  const float width = kind == 1 ? Uniform(rng, 0.75, 1.05) : Uniform(rng, 0.38, 0.5);
  const float depth = kind == 0   ? Uniform(rng, 0.45, 0.72)
                      : kind == 1 ? Uniform(rng, 0.4, 0.5)
                                  : Uniform(rng, 0.5, 0.6);
  const float height = kind == 2 ? Uniform(rng, 0.55, 0.65) : Uniform(rng, 0.5, 1.35);
  const float hw = 0.5f * width, hd = 0.5f * depth;
  const float base = kind == 2 ? 0.06f : Uniform(rng, 0.04, 0.08);
  b.Add(BoxFromTo(-hw, hw, base, height, -hd, hd));
  if (kind == 2) {  // Casters.
    for (float sx : {-1.0f, 1.0f}) {
      for (float sz : {-1.0f, 1.0f}) {
        const Vector3f wheel(sx * (hw - 0.05f), 0.025f, sz * (hd - 0.05f));
        b.Add(Rod(wheel - Vector3f(0.01f, 0, 0), wheel + Vector3f(0.01f, 0, 0), 0.025f, kRodSides));
        b.Add(BoxFromTo(wheel.x() - 0.015f, wheel.x() + 0.015f, 0.03f, base + 0.002f,
                        wheel.z() - 0.015f, wheel.z() + 0.015f));
      }
    }
  } else {
    AddRecessedPlinth(width, depth, base, Uniform(rng, 0.03, 0.05), &b);
  }
  const int drawers =
      kind == 2
          ? 3
          : std::clamp(static_cast<int>(std::round((height - base) / Uniform(rng, 0.28, 0.36))), 2,
                       5);
  const Handle handle = rng->Bernoulli(0.7) ? Handle::kBar : Handle::kEdgePull;
  const float thickness = Uniform(rng, 0.012, 0.02), gap = Uniform(rng, 0.004, 0.008);
  const bool labels = rng->Bernoulli(0.6);
  // A mobile pedestal has a shallow pencil drawer on top.
  const float pencil = kind == 2 ? 0.1f : 0.0f;
  const float step = (height - base - pencil) / drawers;
  for (int i = 0; i <= drawers; ++i) {
    const float y0 = base + i * step;
    const float y1 = i == drawers ? height : y0 + step;
    if (y1 - y0 < 0.01f) continue;
    const Front front = DrawerFront(-hw, hw, y0, y1);
    AddFront(front, -hd, thickness, gap, handle, &b);
    if (labels && y1 - y0 > 0.2f) {
      b.Add(BoxFromTo(front.handle_x - 0.045f, front.handle_x + 0.045f, front.handle_y + 0.03f,
                      front.handle_y + 0.06f, -hd - thickness - 0.004f, -hd - thickness + 0.001f));
    }
  }
  b.Tag(std::to_string(drawers) + "_drawers");
  if (labels) b.Tag("labels");
  return b.Finish();
}

}  // namespace caoa::cad_shapes
