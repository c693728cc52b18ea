// Private to the cad_shapes*.cc files: the parameter draws, part builders and model assembly
// shared by the per-family generators (cad_shapes_chair.cc, cad_shapes_table.cc, ...), and the
// generators that GenerateShape dispatches to. Conventions as in cad_shapes.h.
#pragma once

#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "caoa/sim/cad_shapes.h"

namespace caoa::cad_shapes {

constexpr float kPi = 3.14159265358979f;

// Segments per corner (a quarter turn) of the round parts, by size and role.
constexpr int kRodSides = 2;      // Thin rods and legs: octagons.
constexpr int kCornerSides = 3;   // Rounded corners of slabs and panels.
constexpr int kRoundSides = 6;    // Medium round parts: 24-gons.
constexpr int kSmoothSides = 12;  // Large round parts of rotation-symmetric models: 48-gons.

float Uniform(Rng* rng, double low, double high);
// Index drawn with probability proportional to its weight.
int ChooseWeighted(Rng* rng, const std::vector<double>& weights);
int ChooseIndex(Rng* rng, std::initializer_list<double> weights);

RoundedRect Lerp(const RoundedRect& a, const RoundedRect& b, float t);

// The box between two corners given in any order along each axis.
TriangleMesh BoxFromTo(float x0, float x1, float y0, float y1, float z0, float z1);

// Accumulates the parts of a model, its variant tags and its symmetry.
class ModelBuilder {
 public:
  explicit ModelBuilder(const std::string& category) { tags_.push_back(category); }

  void Add(const TriangleMesh& part) { mesh_.Append(part); }
  // The part and its copy rotated by 180 degrees about Y.
  void AddWithHalfTurn(const TriangleMesh& part) {
    Add(part);
    Add(RotatedY180(part));
  }
  // The part and its copies rotated by 90, 180 and 270 degrees about Y.
  void AddWithQuarterTurns(const TriangleMesh& part) {
    TriangleMesh copy = part;
    for (int i = 0; i < 4; ++i) {
      Add(copy);
      copy = RotatedY90(copy);
    }
  }
  // The part and its mirror image at x = 0.
  void AddMirrored(const TriangleMesh& part) {
    Add(part);
    Add(MirroredX(part));
  }
  void Tag(const std::string& tag) { tags_.push_back(tag); }
  void SetSymmetry(Symmetry symmetry) { symmetry_ = symmetry; }

  GeneratedShape Finish() {
    GeneratedShape shape;
    shape.mesh = std::move(mesh_);
    shape.symmetry = symmetry_;
    for (size_t i = 0; i < tags_.size(); ++i) shape.variant += (i ? "/" : "") + tags_[i];
    return shape;
  }

 private:
  TriangleMesh mesh_;
  std::vector<std::string> tags_;
  Symmetry symmetry_ = Symmetry::kNone;
};

// A leg from the floor to `top_y`, its foot moved outwards (away from the Y axis) by `splay`.
struct LegStyle {
  bool round = false;
  float thickness = 0.04f;
  float taper = 1.0f;  // Foot size relative to the top.
  float splay = 0.0f;
};

LegStyle RandomLegStyle(Rng* rng, float min_thickness, float max_thickness, float max_splay);
TriangleMesh Leg(float x, float z, float top_y, const LegStyle& style);

// Door and drawer fronts: slabs standing out of a carcass face towards -Z, with handles.
enum class Handle { kNone, kBar, kKnob, kEdgePull };

Handle RandomHandle(Rng* rng);

struct Front {
  float x0, x1, y0, y1;
  bool vertical_handle = false;  // Doors: a vertical bar beside the opening edge.
  float handle_x = 0.0f, handle_y = 0.0f;
};

// A drawer front with a centred handle, in its upper part when the drawer is deep.
Front DrawerFront(float x0, float x1, float y0, float y1);
// A door hinged on the left (handle near its right edge) or on the right. The handle sits near
// the top of a low door and at about 0.9-1 m above the door's bottom on a tall one.
Front DoorFront(float x0, float x1, float y0, float y1, bool hinge_left);
void AddHandle(const Front& front, float front_z, Handle handle, ModelBuilder* builder);
// Adds the front slab (with `gap` left around it) and its handle. The carcass face is at
// z = face_z; the front occupies [face_z - thickness, face_z].
void AddFront(const Front& front, float face_z, float thickness, float gap, Handle handle,
              ModelBuilder* builder);
// A carcass of panels (sides, bottom, top, back) spanning x in [-w/2, w/2], y in [y0, y1],
// z in [-d/2, d/2]; its back panel is at +Z and its front is open.
void AddCarcass(float width, float depth, float y0, float y1, float panel, ModelBuilder* builder);
// A plinth recessed at the front (a toe kick) under a carcass.
void AddRecessedPlinth(float width, float depth, float height, float recess, ModelBuilder* builder);

// An open container around the Y axis: the outer wall from `bottom` (y = 0) to `top`
// (y = height) with an optional outward lip at the rim, then the cavity from `cavity_top` at the
// rim down to `cavity_bottom` at y = floor_y, its centre shifted by `cavity_offset_x` (a bath's
// basin).
struct ContainerSpec {
  RoundedRect bottom;
  RoundedRect top;
  float height = 0.5f;
  float lip = 0.0f;
  float lip_height = 0.0f;
  RoundedRect cavity_top;
  RoundedRect cavity_bottom;
  float floor_y = 0.01f;
  float cavity_offset_x = 0.0f;
};

// A container with walls of constant thickness.
ContainerSpec ThinWalledContainer(const RoundedRect& bottom, const RoundedRect& top, float height,
                                  float wall, float floor_thickness);
TriangleMesh OpenContainer(const ContainerSpec& spec, int segments_per_corner);
// A solid of revolution about the Y axis through (radius, y) profile points.
TriangleMesh Lathe(const std::vector<std::pair<float, float>>& profile, int segments_per_corner,
                   bool cyclic = false, float center_x = 0.0f, float center_z = 0.0f);
// A lamp shade: a thin open frustum (ring-shaped solid) from y0 to y1.
TriangleMesh ShadeShell(const RoundedRect& bottom, const RoundedRect& top, float y0, float y1,
                        float thickness, int segments_per_corner);

// The generators of GenerateShape, one per category, by family file.
GeneratedShape GenerateChair(Rng* rng);        // cad_shapes_chair.cc
GeneratedShape GenerateTable(Rng* rng);        // cad_shapes_table.cc
GeneratedShape GenerateSofa(Rng* rng);         // cad_shapes_sofa.cc
GeneratedShape GenerateBed(Rng* rng);          // cad_shapes_bed.cc
GeneratedShape GenerateCabinet(Rng* rng);      // cad_shapes_storage.cc
GeneratedShape GenerateBookshelf(Rng* rng);    // cad_shapes_storage.cc
GeneratedShape GenerateFileCabinet(Rng* rng);  // cad_shapes_storage.cc
GeneratedShape GenerateBathtub(Rng* rng);      // cad_shapes_container.cc
GeneratedShape GenerateTrashBin(Rng* rng);     // cad_shapes_container.cc
GeneratedShape GenerateBox(Rng* rng);          // cad_shapes_container.cc
GeneratedShape GenerateBag(Rng* rng);          // cad_shapes_container.cc
GeneratedShape GenerateDisplay(Rng* rng);      // cad_shapes_appliance.cc
GeneratedShape GenerateLamp(Rng* rng);         // cad_shapes_appliance.cc
GeneratedShape GeneratePrinter(Rng* rng);      // cad_shapes_appliance.cc
GeneratedShape GenerateWasher(Rng* rng);       // cad_shapes_appliance.cc

}  // namespace caoa::cad_shapes
