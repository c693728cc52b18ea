// The part builders and parameter draws shared by the per-family generators.
#include "caoa/sim/cad_shapes_internal.h"

#include <algorithm>

namespace caoa::cad_shapes {

float Uniform(Rng* rng, double low, double high) {
  return static_cast<float>(rng->Uniform(low, high));
}

// Index drawn with probability proportional to its weight.
int ChooseWeighted(Rng* rng, const std::vector<double>& weights) {
  double total = 0.0;
  for (double w : weights) total += w;
  double r = rng->Uniform() * total;
  for (size_t i = 0; i < weights.size(); ++i) {
    if (r < weights[i]) return static_cast<int>(i);
    r -= weights[i];
  }
  return static_cast<int>(weights.size()) - 1;
}
int ChooseIndex(Rng* rng, std::initializer_list<double> weights) {
  return ChooseWeighted(rng, std::vector<double>(weights));
}

RoundedRect Lerp(const RoundedRect& a, const RoundedRect& b, float t) {
  return {a.half_x + t * (b.half_x - a.half_x), a.half_z + t * (b.half_z - a.half_z),
          a.corner_radius + t * (b.corner_radius - a.corner_radius)};
}

TriangleMesh BoxFromTo(float x0, float x1, float y0, float y1, float z0, float z1) {
  return Box({std::min(x0, x1), std::min(y0, y1), std::min(z0, z1)},
             {std::max(x0, x1), std::max(y0, y1), std::max(z0, z1)});
}

LegStyle RandomLegStyle(Rng* rng, float min_thickness, float max_thickness, float max_splay) {
  LegStyle style;
  style.round = rng->Bernoulli(0.45);
  style.thickness = Uniform(rng, min_thickness, max_thickness);
  style.taper = rng->Bernoulli(0.5) ? Uniform(rng, 0.55, 0.95) : 1.0f;
  style.splay = rng->Bernoulli(0.3) ? Uniform(rng, 0.0, max_splay) : 0.0f;
  return style;
}

TriangleMesh Leg(float x, float z, float top_y, const LegStyle& style) {
  const float half = 0.5f * style.thickness;
  const RoundedRect top = style.round ? RoundedRect::Circle(half) : RoundedRect{half, half, 0.0f};
  const float foot_x = x + (x > 0 ? style.splay : x < 0 ? -style.splay : 0.0f);
  const float foot_z = z + (z > 0 ? style.splay : z < 0 ? -style.splay : 0.0f);
  return Loft({{top.Scaled(style.taper), 0.0f, foot_x, foot_z}, {top, top_y, x, z}}, kRodSides);
}

Handle RandomHandle(Rng* rng) {
  return static_cast<Handle>(ChooseIndex(rng, {0.12, 0.5, 0.26, 0.12}));
}

// A drawer front with a centred handle, in its upper part when the drawer is deep.
Front DrawerFront(float x0, float x1, float y0, float y1) {
  Front front{x0, x1, y0, y1};
  front.handle_x = 0.5f * (x0 + x1);
  front.handle_y = y1 - y0 < 0.25f ? 0.5f * (y0 + y1) : y1 - 0.3f * (y1 - y0);
  return front;
}

// A door hinged on the left (handle near its right edge) or on the right. The handle sits near
// the top of a low door and at about 0.9-1 m above the door's bottom on a tall one.
Front DoorFront(float x0, float x1, float y0, float y1, bool hinge_left) {
  Front front{x0, x1, y0, y1};
  front.vertical_handle = true;
  const float inset = std::min(0.05f, 0.2f * (x1 - x0));
  front.handle_x = hinge_left ? x1 - inset : x0 + inset;
  const float middle = 0.5f * (y0 + y1);
  front.handle_y = std::max(middle, std::min(y1 - 0.12f, std::max(middle, y0 + 0.9f)));
  return front;
}

void AddHandle(const Front& front, float front_z, Handle handle, ModelBuilder* builder) {
  const float standoff = 0.028f;
  switch (handle) {
    case Handle::kNone:
      return;
    case Handle::kBar: {
      const float length = front.vertical_handle ? std::min(0.3f, 0.4f * (front.y1 - front.y0))
                                                 : std::min(0.3f, 0.45f * (front.x1 - front.x0));
      const Vector3f axis = front.vertical_handle ? Vector3f::UnitY() : Vector3f::UnitX();
      const Vector3f center(front.handle_x, front.handle_y, front_z - standoff);
      builder->Add(
          Rod(center - 0.5f * length * axis, center + 0.5f * length * axis, 0.006f, kRodSides));
      for (float side : {-1.0f, 1.0f}) {
        const Vector3f foot = center + side * (0.5f * length - 0.012f) * axis;
        builder->Add(Rod(foot + Vector3f(0, 0, standoff + 0.002f), foot, 0.005f, kRodSides));
      }
      return;
    }
    case Handle::kKnob:
      builder->Add(Rod({front.handle_x, front.handle_y, front_z + 0.002f},
                       {front.handle_x, front.handle_y, front_z - 0.026f}, 0.013f, kRodSides));
      return;
    case Handle::kEdgePull: {
      const float half = std::min(0.12f, 0.3f * (front.x1 - front.x0));
      const float cx = front.vertical_handle ? front.handle_x : 0.5f * (front.x0 + front.x1);
      builder->Add(BoxFromTo(cx - half, cx + half, front.y1 - 0.014f, front.y1, front_z - 0.022f,
                             front_z + 0.001f));
      return;
    }
  }
}

// Adds the front slab (with `gap` left around it) and its handle. The carcass face is at
// z = face_z; the front occupies [face_z - thickness, face_z].
void AddFront(const Front& front, float face_z, float thickness, float gap, Handle handle,
              ModelBuilder* builder) {
  const float g = 0.5f * gap;
  builder->Add(BoxFromTo(front.x0 + g, front.x1 - g, front.y0 + g, front.y1 - g, face_z - thickness,
                         face_z + 0.001f));
  AddHandle(front, face_z - thickness, handle, builder);
}

// A carcass of panels (sides, bottom, top, back) spanning x in [-w/2, w/2], y in [y0, y1],
// z in [-d/2, d/2]; its back panel is at +Z and its front is open.
void AddCarcass(float width, float depth, float y0, float y1, float panel, ModelBuilder* builder) {
  const float hw = 0.5f * width, hd = 0.5f * depth;
  builder->Add(BoxFromTo(-hw, -hw + panel, y0, y1, -hd, hd));
  builder->Add(BoxFromTo(hw - panel, hw, y0, y1, -hd, hd));
  builder->Add(BoxFromTo(-hw + panel, hw - panel, y0, y0 + panel, -hd, hd));
  builder->Add(BoxFromTo(-hw + panel, hw - panel, y1 - panel, y1, -hd, hd));
  builder->Add(BoxFromTo(-hw + panel, hw - panel, y0 + panel, y1 - panel, hd - panel, hd));
}

// A plinth recessed at the front (a toe kick) under a carcass.
void AddRecessedPlinth(float width, float depth, float height, float recess,
                       ModelBuilder* builder) {
  builder->Add(BoxFromTo(-0.5f * width + 0.01f, 0.5f * width - 0.01f, 0.0f, height + 0.002f,
                         -0.5f * depth + recess, 0.5f * depth - 0.01f));
}

// A container with walls of constant thickness.
ContainerSpec ThinWalledContainer(const RoundedRect& bottom, const RoundedRect& top, float height,
                                  float wall, float floor_thickness) {
  ContainerSpec spec;
  spec.bottom = bottom;
  spec.top = top;
  spec.height = height;
  spec.cavity_top = top.Inset(wall);
  spec.cavity_bottom = Lerp(bottom, top, floor_thickness / height).Inset(wall);
  spec.floor_y = floor_thickness;
  return spec;
}

TriangleMesh OpenContainer(const ContainerSpec& spec, int segments_per_corner) {
  std::vector<LoftSection> sections = {{spec.bottom, 0.0f}};
  if (spec.lip > 0.0f) {
    const float lip_y = spec.height - spec.lip_height;
    const RoundedRect lip_outline = spec.top.Inset(-spec.lip);
    sections.push_back({Lerp(spec.bottom, spec.top, lip_y / spec.height), lip_y});
    sections.push_back({lip_outline, lip_y});
    sections.push_back({lip_outline, spec.height});
  } else {
    sections.push_back({spec.top, spec.height});
  }
  sections.push_back({spec.cavity_top, spec.height, spec.cavity_offset_x});
  sections.push_back({spec.cavity_bottom, spec.floor_y, spec.cavity_offset_x});
  return Loft(sections, segments_per_corner);
}

// A solid of revolution about the Y axis through (radius, y) profile points.
TriangleMesh Lathe(const std::vector<std::pair<float, float>>& profile, int segments_per_corner,
                   bool cyclic, float center_x, float center_z) {
  std::vector<LoftSection> sections;
  for (const auto& [radius, y] : profile) {
    sections.push_back({RoundedRect::Circle(radius), y, center_x, center_z});
  }
  return Loft(sections, segments_per_corner, cyclic);
}

// A lamp shade: a thin open frustum (ring-shaped solid) from y0 to y1.
TriangleMesh ShadeShell(const RoundedRect& bottom, const RoundedRect& top, float y0, float y1,
                        float thickness, int segments_per_corner) {
  return Loft({{bottom, y0}, {top, y1}, {top.Inset(thickness), y1}, {bottom.Inset(thickness), y0}},
              segments_per_corner, /*cyclic_profile=*/true);
}

}  // namespace caoa::cad_shapes
