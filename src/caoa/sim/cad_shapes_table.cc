#include "caoa/sim/cad_shapes_internal.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "caoa/util/check.h"

namespace caoa::cad_shapes {

// Tables (04379243): rectangular, oval, square and round tops; four legs, panel ends, twin or
// single pedestals, cross bases and tripods; aprons, lower shelves and stretchers; desks with a
// drawer pedestal, a modesty panel or an L-shaped top. Label frequencies follow the real tables
// (about 48% 2-fold, 16% 4-fold, 5% rotation-invariant, the rest asymmetric).
namespace {

enum class TableKind {
  // 2-fold.
  kRectLegs,
  kRectPanelEnds,
  kOvalLegs,
  kRectTwinPedestal,
  // 4-fold.
  kSquareLegs,
  kRoundLegs,
  kSquarePedestal,
  kRoundCrossBase,
  // Rotation-invariant.
  kRoundPedestal,
  // Asymmetric.
  kDeskDrawers,
  kDeskModesty,
  kRoundTripod,
  kCornerDesk,
};

enum class TableUse { kDining, kCoffee, kSide, kCounter };

struct TableTop {
  float height;  // Top surface above the floor.
  float thickness;
  float half_x, half_z;
  float Underside() const { return height - thickness; }
};

TableUse RandomTableUse(Rng* rng) {
  return static_cast<TableUse>(ChooseIndex(rng, {0.6, 0.2, 0.15, 0.05}));
}

float TableHeight(TableUse use, Rng* rng) {
  switch (use) {
    case TableUse::kDining:
      return Uniform(rng, 0.7, 0.78);
    case TableUse::kCoffee:
      return Uniform(rng, 0.36, 0.5);
    case TableUse::kSide:
      return Uniform(rng, 0.5, 0.66);
    case TableUse::kCounter:
      return Uniform(rng, 0.9, 1.05);
  }
  return 0.74f;
}

// Width of a rectangular top, or side of a square one, by use.
float TableSpan(TableUse use, bool square, Rng* rng) {
  switch (use) {
    case TableUse::kDining:
      return square ? Uniform(rng, 0.7, 1.1) : Uniform(rng, 1.0, 1.9);
    case TableUse::kCoffee:
      return square ? Uniform(rng, 0.6, 1.0) : Uniform(rng, 0.8, 1.3);
    case TableUse::kSide:
      return square ? Uniform(rng, 0.4, 0.6) : Uniform(rng, 0.5, 0.8);
    case TableUse::kCounter:
      return square ? Uniform(rng, 0.6, 0.9) : Uniform(rng, 1.0, 1.8);
  }
  return 1.0f;
}

// A rectangular top clearly longer along X than deep, so it is 2-fold but never 4-fold.
TableTop RectTop(TableUse use, Rng* rng) {
  TableTop top;
  top.height = TableHeight(use, rng);
  top.thickness = Uniform(rng, 0.02, 0.05);
  const float width = TableSpan(use, false, rng);
  top.half_x = 0.5f * width;
  top.half_z = 0.5f * std::clamp(width * Uniform(rng, 0.45, 0.72), 0.38f, 1.0f);
  return top;
}

TableTop SquareTop(TableUse use, Rng* rng) {
  TableTop top;
  top.height = TableHeight(use, rng);
  top.thickness = Uniform(rng, 0.02, 0.05);
  top.half_x = top.half_z = 0.5f * TableSpan(use, true, rng);
  return top;
}

void AddTopSlab(const TableTop& top, float corner_radius, int sides, Rng* rng, ModelBuilder* b) {
  const float bevel = rng->Bernoulli(0.3) ? 0.3f * top.thickness : 0.0f;
  b->Add(Slab({top.half_x, top.half_z, corner_radius}, top.Underside(), top.height, sides, bevel));
}

// Rails under the top between legs at (+-lx, +-lz), arranged 2-fold.
void AddApronHalfTurn(float lx, float lz, float top_y, float height, ModelBuilder* b) {
  b->AddWithHalfTurn(BoxFromTo(-lx, lx, top_y - height, top_y + 0.002f, lz - 0.01f, lz + 0.01f));
  b->AddWithHalfTurn(BoxFromTo(lx - 0.01f, lx + 0.01f, top_y - height, top_y + 0.002f, -lz, lz));
}

// Four legs at (+-lx, +-lz) placed as two half-turn pairs, with optional apron, lower shelf or
// H stretcher: everything 2-fold.
std::string AddFourLegsHalfTurn(const TableTop& top, float lx, float lz, const LegStyle& style,
                                Rng* rng, ModelBuilder* b) {
  const float leg_top = top.Underside() + 0.005f;
  b->AddWithHalfTurn(Leg(lx, lz, leg_top, style));
  b->AddWithHalfTurn(Leg(-lx, lz, leg_top, style));
  std::string extras = style.round ? "round_legs" : "square_legs";
  if (rng->Bernoulli(0.55)) {
    AddApronHalfTurn(lx, lz, top.Underside(), Uniform(rng, 0.05, 0.1), b);
    extras += "/apron";
  }
  const int lower = ChooseIndex(rng, {0.55, 0.25, 0.2});
  const float y = Uniform(rng, 0.1, std::min(0.25f, 0.4f * top.height));
  if (lower == 1) {  // A lower shelf between the legs (centred, so 2-fold by itself).
    b->Add(BoxFromTo(-lx, lx, y, y + 0.02f, -lz, lz));
    extras += "/shelf";
  } else if (lower == 2) {  // An H stretcher.
    b->AddWithHalfTurn(BoxFromTo(lx - 0.012f, lx + 0.012f, y, y + 0.025f, -lz, lz));
    b->Add(BoxFromTo(-lx, lx, y, y + 0.025f, -0.012f, 0.012f));
    extras += "/stretcher";
  }
  return extras;
}

void BuildRectTable(TableKind kind, Rng* rng, ModelBuilder* b) {
  const TableUse use = RandomTableUse(rng);
  TableTop top = RectTop(use, rng);
  const bool light = use == TableUse::kSide || use == TableUse::kCoffee;
  const LegStyle style = RandomLegStyle(rng, light ? 0.03 : 0.04, light ? 0.06 : 0.08, 0.05);
  b->Tag(kind == TableKind::kOvalLegs ? "oval" : "rectangular");
  switch (kind) {
    case TableKind::kRectLegs:
    case TableKind::kOvalLegs: {
      const bool oval = kind == TableKind::kOvalLegs;
      const float corner = oval ? top.half_z * Uniform(rng, 0.6, 1.0) : Uniform(rng, 0.002, 0.05);
      AddTopSlab(top, corner, oval ? kSmoothSides : kCornerSides, rng, b);
      // Legs on the diagonal of the rounded corner, `margin` inside the outline.
      const float margin = Uniform(rng, 0.03, 0.1) + 0.5f * style.thickness;
      const float along = std::max(0.0f, corner - margin) * 0.70710678f;
      const float lx = oval ? top.half_x - corner + along : top.half_x - margin;
      const float lz = oval ? top.half_z - corner + along : top.half_z - margin;
      b->Tag("legs");
      b->Tag(AddFourLegsHalfTurn(top, lx, lz, style, rng, b));
      break;
    }
    case TableKind::kRectPanelEnds: {
      AddTopSlab(top, Uniform(rng, 0.002, 0.03), kCornerSides, rng, b);
      const float inset = Uniform(rng, 0.02, 0.12), t = Uniform(rng, 0.025, 0.06);
      const float x = top.half_x - inset - 0.5f * t;
      b->AddWithHalfTurn(BoxFromTo(x - 0.5f * t, x + 0.5f * t, 0.0f, top.Underside() + 0.002f,
                                   -top.half_z + inset, top.half_z - inset));
      b->Tag("panel_ends");
      if (rng->Bernoulli(0.6)) {
        const float y = Uniform(rng, 0.1, 0.3 * top.height);
        b->Add(BoxFromTo(-x, x, y, y + 0.05f, -0.015f, 0.015f));
        b->Tag("stretcher");
      }
      break;
    }
    case TableKind::kRectTwinPedestal: {
      AddTopSlab(top, Uniform(rng, 0.002, 0.05), kCornerSides, rng, b);
      const float x = top.half_x * Uniform(rng, 0.45, 0.65), r = Uniform(rng, 0.03, 0.06);
      TriangleMesh pedestal = Cylinder({x, 0.03f, 0}, r, top.Underside() - 0.028f, kRoundSides);
      pedestal.Append(
          BoxFromTo(x - 0.04f, x + 0.04f, 0.0f, 0.04f, -0.85f * top.half_z, 0.85f * top.half_z));
      b->AddWithHalfTurn(pedestal);
      b->Tag("twin_pedestal");
      break;
    }
    default:
      CAOA_CHECK(false) << "not a rectangular table kind";
  }
  b->SetSymmetry(Symmetry::kRotate2);
}

void BuildFourFoldTable(TableKind kind, Rng* rng, ModelBuilder* b) {
  const TableUse use = RandomTableUse(rng);
  TableTop top = SquareTop(use, rng);
  const bool round = kind == TableKind::kRoundLegs || kind == TableKind::kRoundCrossBase;
  const float corner = round ? top.half_x : Uniform(rng, 0.002, 0.05);
  AddTopSlab(top, corner, round ? kSmoothSides : kCornerSides, rng, b);
  b->Tag(round ? "round" : "square");
  const float underside = top.Underside();
  switch (kind) {
    case TableKind::kSquareLegs:
    case TableKind::kRoundLegs: {
      const LegStyle style = RandomLegStyle(rng, 0.035, 0.07, 0.05);
      const float a = round ? top.half_x * Uniform(rng, 0.42, 0.6)
                            : top.half_x - Uniform(rng, 0.03, 0.09) - 0.5f * style.thickness;
      b->AddWithQuarterTurns(Leg(a, a, underside + 0.005f, style));
      b->Tag("legs");
      if (!round && rng->Bernoulli(0.55)) {
        b->AddWithQuarterTurns(BoxFromTo(-a, a, underside - Uniform(rng, 0.05, 0.1),
                                         underside + 0.002f, a - 0.01f, a + 0.01f));
        b->Tag("apron");
      }
      const int lower = ChooseIndex(rng, {0.6, 0.25, 0.15});
      const float y = Uniform(rng, 0.1, std::min(0.25f, 0.4f * top.height));
      if (lower == 1) {
        b->Add(round ? Slab(RoundedRect::Circle(a * 1.05f), y, y + 0.02f, kSmoothSides)
                     : BoxFromTo(-a, a, y, y + 0.02f, -a, a));
        b->Tag("shelf");
      } else if (lower == 2) {  // X stretcher: one diagonal rail and its quarter-turn copy.
        const TriangleMesh rail = OrientedBox({0.0f, y + 0.0125f, 0.0f}, RotationY(0.25f * kPi),
                                              {a * 1.41421356f, 0.0125f, 0.012f});
        b->Add(rail);
        b->Add(RotatedY90(rail));
        b->Tag("cross_stretcher");
      }
      break;
    }
    case TableKind::kSquarePedestal: {
      const float c = Uniform(rng, 0.04, 0.1), foot = top.half_x * Uniform(rng, 0.45, 0.7);
      b->Add(BoxFromTo(-c, c, 0.03f, underside + 0.002f, -c, c));
      b->Add(BoxFromTo(-foot, foot, 0.0f, 0.035f, -foot, foot));
      b->Tag("pedestal");
      break;
    }
    case TableKind::kRoundCrossBase: {
      const float foot = top.half_x * Uniform(rng, 0.6, 0.85), w = Uniform(rng, 0.03, 0.06);
      b->Add(Cylinder({0, 0.03f, 0}, Uniform(rng, 0.035, 0.07), underside - 0.028f, kRoundSides));
      const TriangleMesh bar = BoxFromTo(-foot, foot, 0.0f, Uniform(rng, 0.04, 0.08), -w, w);
      b->Add(bar);
      b->Add(RotatedY90(bar));
      b->Tag("cross_base");
      break;
    }
    default:
      CAOA_CHECK(false) << "not a 4-fold table kind";
  }
  b->SetSymmetry(Symmetry::kRotate4);
}

void BuildRoundPedestalTable(Rng* rng, ModelBuilder* b) {
  const TableUse use = RandomTableUse(rng);
  TableTop top = SquareTop(use, rng);
  AddTopSlab(top, top.half_x, kSmoothSides, rng, b);
  const float underside = top.Underside(), column = Uniform(rng, 0.035, 0.08);
  const float foot = top.half_x * Uniform(rng, 0.45, 0.7);
  b->Add(Cylinder({0, 0.02f, 0}, column, underside - 0.018f, kSmoothSides));
  if (rng->Bernoulli(0.5)) {
    b->Add(Slab(RoundedRect::Circle(foot), 0.0f, Uniform(rng, 0.02, 0.05), kSmoothSides, 0.01f));
    b->Tag("round/pedestal/disc_foot");
  } else {
    b->Add(
        Lathe({{foot, 0.0f}, {foot, 0.015f}, {0.55f * foot, 0.06f}, {column, 0.2f}}, kSmoothSides));
    b->Tag("round/pedestal/tulip_foot");
  }
  b->SetSymmetry(Symmetry::kRotateInf);
}

// A drawer pedestal under one end of a desk, its drawers facing the front (-Z).
void AddDrawerPedestal(float x_inner, float x_outer, float top_y, float half_z, Rng* rng,
                       ModelBuilder* b) {
  const float x0 = std::min(x_inner, x_outer), x1 = std::max(x_inner, x_outer);
  const float face_z = -half_z + 0.02f, plinth = Uniform(rng, 0.0, 0.08);
  b->Add(BoxFromTo(x0, x1, 0.0f, top_y + 0.002f, face_z, half_z - 0.02f));
  const int drawers = rng->UniformInt(2, 4);
  const Handle handle = RandomHandle(rng);
  const float step = (top_y - plinth) / drawers;
  for (int i = 0; i < drawers; ++i) {
    AddFront(DrawerFront(x0, x1, plinth + i * step, plinth + (i + 1) * step), face_z, 0.018f,
             0.004f, handle, b);
  }
}

void BuildAsymmetricTable(TableKind kind, Rng* rng, ModelBuilder* b) {
  switch (kind) {
    case TableKind::kDeskDrawers:
    case TableKind::kDeskModesty: {
      TableTop top = RectTop(TableUse::kDining, rng);
      top.half_x = std::max(top.half_x, 0.55f);
      AddTopSlab(top, Uniform(rng, 0.002, 0.02), kCornerSides, rng, b);
      const float underside = top.Underside(), t = Uniform(rng, 0.025, 0.05);
      const float side = rng->Bernoulli(0.5) ? 1.0f : -1.0f;
      b->Tag("desk");
      if (kind == TableKind::kDeskDrawers) {
        const float width = Uniform(rng, 0.35, std::min(0.48f, 0.8f * top.half_x));
        AddDrawerPedestal(side * (top.half_x - 0.02f - width), side * (top.half_x - 0.02f),
                          underside, top.half_z, rng, b);
        b->Tag("drawer_pedestal");
        const float x = -side * (top.half_x - 0.05f);
        if (rng->Bernoulli(0.5)) {
          const LegStyle style = RandomLegStyle(rng, 0.035, 0.06, 0.0);
          for (float sz : {-1.0f, 1.0f})
            b->Add(Leg(x, sz * (top.half_z - 0.05f), underside, style));
        } else {
          b->Add(BoxFromTo(x - 0.5f * t, x + 0.5f * t, 0.0f, underside + 0.002f,
                           -top.half_z + 0.03f, top.half_z - 0.03f));
        }
      } else {
        const float x = top.half_x - 0.03f - 0.5f * t;
        b->AddWithHalfTurn(BoxFromTo(x - 0.5f * t, x + 0.5f * t, 0.0f, underside + 0.002f,
                                     -top.half_z + 0.03f, top.half_z - 0.03f));
      }
      if (kind == TableKind::kDeskModesty || rng->Bernoulli(0.5)) {  // At the back (+Z).
        const float z = top.half_z - Uniform(rng, 0.03, 0.12);
        b->Add(BoxFromTo(-top.half_x + 0.04f, top.half_x - 0.04f,
                         underside - Uniform(rng, 0.25, 0.45), underside + 0.002f, z - 0.01f,
                         z + 0.01f));
        b->Tag("modesty_panel");
      }
      break;
    }
    case TableKind::kRoundTripod: {
      TableTop top = SquareTop(RandomTableUse(rng), rng);
      AddTopSlab(top, top.half_x, kSmoothSides, rng, b);
      const float r_top = top.half_x * Uniform(rng, 0.3, 0.55);
      const float r_foot = r_top + Uniform(rng, 0.0, 0.12), radius = Uniform(rng, 0.018, 0.035);
      for (int k = 0; k < 3; ++k) {  // One leg at the back, two at the front.
        const float angle = 0.5f * kPi + 2.0f * kPi * k / 3.0f;
        const Vector3f dir(std::cos(angle), 0.0f, std::sin(angle));
        b->Add(Rod(r_foot * dir, r_top * dir + Vector3f(0, top.Underside() + 0.005f, 0), radius,
                   kRodSides));
      }
      b->Tag("round/tripod");
      break;
    }
    case TableKind::kCornerDesk: {
      const float height = TableHeight(TableUse::kDining, rng), t = Uniform(rng, 0.02, 0.04);
      const float hw = 0.5f * Uniform(rng, 1.2, 1.8), hd = 0.5f * Uniform(rng, 1.1, 1.6);
      const float main_depth = Uniform(rng, 0.55, 0.75), return_width = Uniform(rng, 0.5, 0.7);
      const float s = rng->Bernoulli(0.5) ? 1.0f : -1.0f;  // Side of the return.
      const float y0 = height - t;
      b->Add(BoxFromTo(-hw, hw, y0, height, hd - main_depth, hd));
      b->Add(BoxFromTo(s * hw, s * (hw - return_width), y0, height, -hd, hd - main_depth + 0.001f));
      const LegStyle style = RandomLegStyle(rng, 0.04, 0.06, 0.0);
      const float e = 0.05f;
      for (const Eigen::Vector2f& p :
           {Eigen::Vector2f(-hw + e, hd - e), Eigen::Vector2f(hw - e, hd - e),
            Eigen::Vector2f(-s * (hw - e), hd - main_depth + e),
            Eigen::Vector2f(s * (hw - e), -hd + e),
            Eigen::Vector2f(s * (hw - return_width + e), -hd + e)}) {
        b->Add(Leg(p.x(), p.y(), y0 + 0.003f, style));
      }
      b->Tag("corner_desk");
      break;
    }
    default:
      CAOA_CHECK(false) << "not an asymmetric table kind";
  }
  b->SetSymmetry(Symmetry::kNone);
}

}  // namespace

GeneratedShape GenerateTable(Rng* rng) {
  ModelBuilder b("table");
  const TableKind kind = static_cast<TableKind>(ChooseIndex(
      rng, {0.28, 0.08, 0.07, 0.05, 0.08, 0.04, 0.02, 0.02, 0.06, 0.12, 0.08, 0.05, 0.05}));
  switch (kind) {
    case TableKind::kRectLegs:
    case TableKind::kRectPanelEnds:
    case TableKind::kOvalLegs:
    case TableKind::kRectTwinPedestal:
      BuildRectTable(kind, rng, &b);
      break;
    case TableKind::kSquareLegs:
    case TableKind::kRoundLegs:
    case TableKind::kSquarePedestal:
    case TableKind::kRoundCrossBase:
      BuildFourFoldTable(kind, rng, &b);
      break;
    case TableKind::kRoundPedestal:
      BuildRoundPedestalTable(rng, &b);
      break;
    default:
      BuildAsymmetricTable(kind, rng, &b);
  }
  return b.Finish();
}

}  // namespace caoa::cad_shapes
