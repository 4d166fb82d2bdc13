// The world a trial runs in, as MJCF: the robot's model with the floor, the scenario's objects,
// the contact pairs and the stance keyframe added (BuildWorld). Its compilation and the
// simulation of it are in world.cc.
#include "legi/sim/world.h"

#include <tinyxml2.h>

#include <cmath>
#include <cstring>
#include <sstream>

#include "legi/common/error.h"
#include "legi/common/paths.h"

namespace legi::sim {
namespace {

std::string Fmt(std::initializer_list<double> v) {
  std::ostringstream os;
  os.precision(9);
  bool first = true;
  for (double x : v) {
    os << (first ? "" : " ") << x;
    first = false;
  }
  return os.str();
}

tinyxml2::XMLElement* Child(tinyxml2::XMLElement* parent, const char* name, const std::string& file) {
  tinyxml2::XMLElement* e = parent->FirstChildElement(name);
  if (!e) throw InputError(file, std::string("<") + name + ">", "missing");
  return e;
}

// body with the given name anywhere under e
tinyxml2::XMLElement* FindBody(tinyxml2::XMLElement* e, const char* name) {
  for (tinyxml2::XMLElement* c = e->FirstChildElement("body"); c; c = c->NextSiblingElement("body")) {
    const char* n = c->Attribute("name");
    if (n && std::strcmp(n, name) == 0) return c;
    if (tinyxml2::XMLElement* f = FindBody(c, name)) return f;
  }
  return nullptr;
}

// the geom of that name under e, or null
tinyxml2::XMLElement* FindGeom(tinyxml2::XMLElement* e, const char* name) {
  for (tinyxml2::XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
    const char* n = c->Attribute("name");
    if (std::strcmp(c->Name(), "geom") == 0 && n && std::strcmp(n, name) == 0) return c;
    if (tinyxml2::XMLElement* f = FindGeom(c, name)) return f;
  }
  return nullptr;
}

// floor colours, only for the eye (videos)
const char* SurfaceRgba(const std::string& surface) {
  if (surface == "carpet") return "0.35 0.38 0.5 1";
  if (surface == "concrete") return "0.55 0.55 0.53 1";
  if (surface == "marble") return "0.85 0.85 0.82 1";
  return "0.5 0.5 0.5 1";
}

}  // namespace

ModelFiles ModelFiles::Default() {
  return {ProjectPath("models/weaver/weaver.xml"), ProjectPath("models/weaver/servos.yaml"),
          ProjectPath("models/surfaces.yaml"), ProjectPath("models/weaver/controller.yaml")};
}

namespace {

// the trial's surface and objects, randomised (draws in this order: the objects' friction, then
// each object's x, y and yaw)
WorldSpec PlaceWorld(const scenario::Scenario& s, const ModelFiles& files, Rng& rng) {
  std::map<std::string, scenario::Surface> surfaces = scenario::LoadSurfaces(files.surfaces, s.model);
  auto it = surfaces.find(s.surface);
  if (it == surfaces.end()) {
    std::string names;
    for (const auto& kv : surfaces) names += (names.empty() ? "" : " | ") + kv.first;
    throw InputError(s.file, "surface",
                     "'" + s.surface + "' is not in " + files.surfaces + " (" + names + ")");
  }
  WorldSpec w;
  w.mjcf_file = files.mjcf;
  w.surface = s.surface;
  w.tip_friction = it->second.tip_friction;
  w.tip_object_friction = it->second.tip_object_friction;
  w.object_friction = it->second.object_friction;
  w.object_rolling_m = it->second.object_rolling_m;
  w.object_spin_m = it->second.object_spin_m;
  if (s.randomize.friction_frac > 0) {
    w.object_friction *= 1.0 + rng.Uniform(-s.randomize.friction_frac, s.randomize.friction_frac);
  }
  w.robot_x_m = s.robot_x_m;
  w.robot_y_m = s.robot_y_m;
  w.robot_yaw_rad = s.robot_yaw_rad;
  const double cr = std::cos(s.robot_yaw_rad), sr = std::sin(s.robot_yaw_rad);
  for (const auto& o : s.objects) {
    PlacedObject p;
    p.spec = o;
    double bx = o.x_m, by = o.y_m, yaw = o.yaw_rad;
    if (s.randomize.position_m > 0) {
      bx += rng.Uniform(-s.randomize.position_m, s.randomize.position_m);
      by += rng.Uniform(-s.randomize.position_m, s.randomize.position_m);
    }
    if (s.randomize.yaw_rad > 0) yaw += rng.Uniform(-s.randomize.yaw_rad, s.randomize.yaw_rad);
    p.x_m = s.robot_x_m + cr * bx - sr * by;
    p.y_m = s.robot_y_m + sr * bx + cr * by;
    p.yaw_rad = yaw + s.robot_yaw_rad;
    w.objects.push_back(p);
  }
  return w;
}

// the robot's stance keyframe (free joint and hinges), taken out of the document: the world's
// keyframe replaces it
std::vector<double> TakeRobotKeyframe(tinyxml2::XMLElement* root, const std::string& file) {
  std::vector<double> qpos;
  tinyxml2::XMLElement* keyframe = root->FirstChildElement("keyframe");
  if (keyframe) {
    for (tinyxml2::XMLElement* k = keyframe->FirstChildElement("key"); k;
         k = k->NextSiblingElement("key")) {
      const char* n = k->Attribute("name");
      if (n && std::strcmp(n, "stance") == 0 && k->Attribute("qpos")) {
        std::istringstream is(k->Attribute("qpos"));
        double v;
        while (is >> v) qpos.push_back(v);
      }
    }
    root->DeleteChild(keyframe);
  }
  if (qpos.size() != 7 + kJoints) {
    throw InputError(file, "keyframe stance",
                     "missing or not " + std::to_string(7 + kJoints) + " values (free joint + " +
                         std::to_string(kJoints) + " hinges)");
  }
  return qpos;
}

// the floor: its friction and condim rule every contact with it (priority) except the feet's
// pairs
void AddFloor(tinyxml2::XMLDocument& doc, tinyxml2::XMLElement* worldbody, const WorldSpec& w) {
  tinyxml2::XMLElement* floor = doc.NewElement("geom");
  floor->SetAttribute("name", "floor");
  floor->SetAttribute("type", "plane");
  floor->SetAttribute(
      "size", Fmt({scenario::kFloorHalfM, scenario::kFloorHalfM, 0.05}).c_str());
  floor->SetAttribute("contype", 1);
  floor->SetAttribute("conaffinity", 1);
  floor->SetAttribute("priority", 1);
  // sliding, spinning and rolling: an object on it stops rolling as on the real floor (condim 3
  // has no rolling resistance: a ball would roll on forever)
  floor->SetAttribute("condim", 6);
  floor->SetAttribute(
      "friction", Fmt({w.object_friction, w.object_spin_m, w.object_rolling_m}).c_str());
  floor->SetAttribute("rgba", SurfaceRgba(w.surface));
  worldbody->InsertFirstChild(floor);
}

// the objects, each a free body (or a fixed one) with a uniform-density geom of the given mass;
// a free object's pose is appended to qpos
void AddObjects(tinyxml2::XMLDocument& doc, tinyxml2::XMLElement* worldbody, const WorldSpec& w,
                std::vector<double>* qpos) {
  for (const auto& p : w.objects) {
    const auto& o = p.spec;
    std::string name = "obj_" + o.name;
    double z = o.Height() / 2;
    tinyxml2::XMLElement* body = doc.NewElement("body");
    body->SetAttribute("name", name.c_str());
    body->SetAttribute("pos", Fmt({p.x_m, p.y_m, z}).c_str());
    body->SetAttribute("euler", Fmt({0, 0, p.yaw_rad}).c_str());
    if (!o.fixed) {
      tinyxml2::XMLElement* joint = doc.NewElement("freejoint");
      joint->SetAttribute("name", name.c_str());
      body->InsertEndChild(joint);
    }
    tinyxml2::XMLElement* g = doc.NewElement("geom");
    g->SetAttribute("name", name.c_str());
    g->SetAttribute("type", scenario::ShapeName(o.shape));
    switch (o.shape) {
      case scenario::Shape::kBox:
        g->SetAttribute("size", Fmt({o.HalfX(), o.HalfY(), o.Height() / 2}).c_str());
        break;
      case scenario::Shape::kCylinder:
        g->SetAttribute("size", Fmt({o.size_m[0] / 2, o.size_m[1] / 2}).c_str());
        if (o.lying) g->SetAttribute("euler", Fmt({M_PI / 2, 0, 0}).c_str());
        break;
      case scenario::Shape::kSphere:
        g->SetAttribute("size", Fmt({o.size_m[0] / 2}).c_str());
        break;
    }
    g->SetAttribute("mass", Fmt({o.mass_kg}).c_str());
    g->SetAttribute("contype", 1);
    g->SetAttribute("conaffinity", 3);
    // cardboard or plastic on the legs' aluminium and rubber
    g->SetAttribute("friction", "0.5 0.005 0.0001");
    g->SetAttribute("rgba", "0.8 0.55 0.3 1");
    body->InsertEndChild(g);
    worldbody->InsertEndChild(body);
    if (!o.fixed) {
      qpos->insert(qpos->end(), {p.x_m, p.y_m, z, std::cos(p.yaw_rad / 2), 0, 0,
                                 std::sin(p.yaw_rad / 2)});
    }
  }
}

// a contact pair of every foot with geom `other`, at the given sliding friction
void AddFootPairs(tinyxml2::XMLDocument& doc, tinyxml2::XMLElement* contact, const char* other,
                  double friction) {
  for (const char* leg : kLegNames) {
    tinyxml2::XMLElement* pair = doc.NewElement("pair");
    pair->SetAttribute("geom1", (std::string(leg) + "_foot").c_str());
    pair->SetAttribute("geom2", other);
    pair->SetAttribute("condim", 3);
    pair->SetAttribute("friction", Fmt({friction, friction, 0.005, 0.0001, 0.0001}).c_str());
    contact->InsertEndChild(pair);
  }
}

// feet and torso against the floor: explicit pairs with the rubber's friction
tinyxml2::XMLElement* AddFloorPairs(tinyxml2::XMLDocument& doc, tinyxml2::XMLElement* root,
                                    const WorldSpec& w) {
  tinyxml2::XMLElement* contact = root->FirstChildElement("contact");
  if (!contact) {
    contact = doc.NewElement("contact");
    root->InsertEndChild(contact);
  }
  AddFootPairs(doc, contact, "floor", w.tip_friction);
  tinyxml2::XMLElement* torso = doc.NewElement("pair");
  torso->SetAttribute("geom1", "torso");
  torso->SetAttribute("geom2", "floor");
  torso->SetAttribute("condim", 3);
  torso->SetAttribute("friction", Fmt({0.5, 0.5, 0.005, 0.0001, 0.0001}).c_str());
  contact->InsertEndChild(torso);
  return contact;
}

// the stance keyframe of the whole world
void AddKeyframe(tinyxml2::XMLDocument& doc, tinyxml2::XMLElement* root,
                 const std::vector<double>& qpos) {
  tinyxml2::XMLElement* keyframe = doc.NewElement("keyframe");
  tinyxml2::XMLElement* key = doc.NewElement("key");
  key->SetAttribute("name", "stance");
  std::ostringstream os;
  os.precision(9);
  for (size_t i = 0; i < qpos.size(); ++i) os << (i ? " " : "") << qpos[i];
  key->SetAttribute("qpos", os.str().c_str());
  keyframe->InsertEndChild(key);
  root->InsertEndChild(keyframe);
}

std::string Print(const tinyxml2::XMLDocument& doc) {
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

// a slippery sheet under a stance foot: where the foot stands comes from the compiled world (w.xml)
// at its stance keyframe; the sheet is 2 mm thick, so the foot stands on it and not the floor
void AddSlipperyPatch(tinyxml2::XMLDocument& doc, tinyxml2::XMLElement* worldbody,
                      tinyxml2::XMLElement* contact, const scenario::Scenario& s,
                      const ModelFiles& files, WorldSpec* w) {
  const scenario::SlipperyPatch& patch = s.faults.slippery_patch;
  auto m = CompileMjcf(w->xml);
  std::unique_ptr<mjData, DataDeleter> d(mj_makeData(m.get()));
  mj_resetDataKeyframe(m.get(), d.get(), mj_name2id(m.get(), mjOBJ_KEY, "stance"));
  mj_kinematics(m.get(), d.get());
  int site = mj_name2id(m.get(), mjOBJ_SITE, (patch.leg + "_tip").c_str());
  if (site < 0) throw InputError(files.mjcf, "site " + patch.leg + "_tip", "missing");
  w->has_patch = true;
  w->patch_x_m = d->site_xpos[3 * site];
  w->patch_y_m = d->site_xpos[3 * site + 1];
  w->patch_friction = patch.friction;
  constexpr double kThick = 0.002;  // metre
  tinyxml2::XMLElement* g = doc.NewElement("geom");
  g->SetAttribute("name", "slippery_patch");
  g->SetAttribute("type", "box");
  g->SetAttribute("size", Fmt({patch.size_m / 2, patch.size_m / 2, kThick / 2}).c_str());
  g->SetAttribute("pos", Fmt({w->patch_x_m, w->patch_y_m, kThick / 2}).c_str());
  g->SetAttribute("euler", Fmt({0, 0, s.robot_yaw_rad}).c_str());
  g->SetAttribute("contype", 0);
  g->SetAttribute("conaffinity", 0);
  g->SetAttribute("rgba", "0.55 0.75 0.95 0.8");
  worldbody->InsertAfterChild(worldbody->FirstChildElement("geom"), g);
  AddFootPairs(doc, contact, "slippery_patch", patch.friction);
}

}  // namespace

WorldSpec BuildWorld(const scenario::Scenario& s, const ModelFiles& files, Rng& rng) {
  WorldSpec w = PlaceWorld(s, files, rng);

  // the robot's MJCF
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(files.mjcf.c_str()) != tinyxml2::XML_SUCCESS) {
    throw InputError(files.mjcf, "", std::string("cannot read MJCF: ") + doc.ErrorStr());
  }
  tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::strcmp(root->Name(), "mujoco") != 0) {
    throw InputError(files.mjcf, "<mujoco>", "root element missing");
  }
  tinyxml2::XMLElement* worldbody = Child(root, "worldbody", files.mjcf);
  tinyxml2::XMLElement* base = FindBody(worldbody, "base_link");
  if (!base) throw InputError(files.mjcf, "body base_link", "missing");
  std::vector<double> qpos = TakeRobotKeyframe(root, files.mjcf);

  // robot pose in the world
  qpos[0] = s.robot_x_m;
  qpos[1] = s.robot_y_m;
  qpos[3] = std::cos(s.robot_yaw_rad / 2);
  qpos[4] = 0;
  qpos[5] = 0;
  qpos[6] = std::sin(s.robot_yaw_rad / 2);
  base->SetAttribute("pos", Fmt({qpos[0], qpos[1], qpos[2]}).c_str());
  base->SetAttribute("quat", Fmt({qpos[3], 0, 0, qpos[6]}).c_str());

  // the feet's rubber on objects: the feet touch nothing else through their own geom friction
  // (their floor and patch contacts are explicit pairs), and their priority over the objects'
  // makes it the contact's friction
  for (const char* leg : kLegNames) {
    tinyxml2::XMLElement* foot = FindGeom(worldbody, (std::string(leg) + "_foot").c_str());
    if (!foot) throw InputError(files.mjcf, std::string("geom ") + leg + "_foot", "missing");
    foot->SetAttribute("friction", Fmt({w.tip_object_friction, 0.005, 0.0001}).c_str());
    foot->SetAttribute("priority", 2);
  }
  AddFloor(doc, worldbody, w);
  AddObjects(doc, worldbody, w, &qpos);
  tinyxml2::XMLElement* contact = AddFloorPairs(doc, root, w);
  AddKeyframe(doc, root, qpos);
  w.xml = Print(doc);
  if (s.faults.slippery_patch.enabled) {
    AddSlipperyPatch(doc, worldbody, contact, s, files, &w);
    w.xml = Print(doc);
  }
  return w;
}

}  // namespace legi::sim
