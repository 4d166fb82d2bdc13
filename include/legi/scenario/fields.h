// A scenario section's fields, each declared once: its key, its unit, its rule, what it does and
// its default (the struct's own initialiser). One Visit function per section lists them; the
// visitors read them from YAML (with the section's checks and messages), write the section's
// table of docs/scenario.md (which a test holds the file to) and write the section as a trial
// ran it, every default filled in (EffectiveScenario, the records' provenance).
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "legi/scenario/camera_params.h"
#include "legi/scenario/perception_params.h"
#include "legi/scenario/scenario.h"

namespace legi::scenario {

// The rule a number meets, in the file's unit, and how the file's unit maps to the struct's.
struct NumberRule {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;  // > lo rather than >= lo; < hi rather than <= hi
  bool required = false;
  double scale = 1;  // the struct holds the file's value times this (kMm, kDeg)
  std::string also;  // a further rule checked elsewhere, for the docs ("within every leg's reach")

  NumberRule& Above(double v) { lo = v; lo_open = true; return *this; }
  NumberRule& AtLeast(double v) { lo = v; lo_open = false; return *this; }
  NumberRule& Below(double v) { hi = v; hi_open = true; return *this; }
  NumberRule& AtMost(double v) { hi = v; hi_open = false; return *this; }
  NumberRule& Required() { required = true; return *this; }
  NumberRule& Scale(double s) { scale = s; return *this; }
  NumberRule& Also(std::string text) { also = std::move(text); return *this; }
};

// What a field is for, in the docs: its unit in words ("metre") and what it does.
struct FieldText {
  const char* unit;
  const char* what;
};

class FieldVisitor {
 public:
  virtual ~FieldVisitor() = default;
  virtual void Number(const char* key, double* value, const NumberRule& rule,
                      const FieldText& text) = 0;
  // a word from `allowed` (the docs may explain each: allowed_text, "" to list them); an empty
  // `allowed` takes any word, checked where it is used (allowed_text then says against what)
  virtual void Word(const char* key, std::string* value, const std::vector<std::string>& allowed,
                    bool required, const char* allowed_text, const FieldText& text) = 0;
  // a whole number within [lo, hi]
  virtual void Integer(const char* key, long long* value, long long lo, long long hi,
                       const FieldText& text) = 0;
  virtual void Bool(const char* key, bool* value, const FieldText& text) = 0;
  // a [min, max] pair of numbers, min below max
  virtual void Range(const char* key, double* lo, double* hi, const FieldText& text) = 0;
  // a list of `count` numbers (`names` says what each is, "[x, y, z]"), each meeting `rule`
  virtual void Numbers(const char* key, double* values, int count, const NumberRule& rule,
                       const char* names, const FieldText& text) = 0;
  // a mapping within the section, its fields listed by `visit`
  virtual void Section(const char* key, const char* what,
                       const std::function<void(FieldVisitor&)>& visit) = 0;
  // a mapping whose presence is itself a setting (*present: given in the file; an injected
  // fault, the walk), its fields listed by `visit`
  virtual void Optional(const char* key, bool* present, const char* what,
                        const std::function<void(FieldVisitor&)>& visit) = 0;
};

// The sections whose fields are declared here (the top level's scalars, objects,
// overload_threshold and model are still read by hand, in scenario.cc)
void VisitRobot(Scenario& s, FieldVisitor& v);         // robot:
void VisitRandomize(Randomize& r, FieldVisitor& v);    // randomize: (and randomize.plant:)
void VisitWalk(WalkSpec& w, FieldVisitor& v);          // walk:
void VisitExpect(Expect& e, FieldVisitor& v);          // expect:
void VisitCamera(CameraParams& c, FieldVisitor& v);    // camera: (and camera.noise:)
void VisitPerception(PerceptionParams& p, FieldVisitor& v);  // perception:
void VisitFaults(FaultParams& f, FieldVisitor& v);     // faults: (and its sections)

// The scenario as a trial runs it: every key the reader knows, with the file's values and every
// default filled in, in the file's own keys and units (what provenance.scenario holds). As
// YAML it reads back to the same scenario: ParseScenario(EffectiveScenario(s).dump()).
nlohmann::json EffectiveScenario(const Scenario& s);

// The section's table for docs/scenario.md (markdown rows with a header), its keys prefixed
// with `prefix` ("walk." for walk.step_height_m); defaults from a default-constructed struct.
// inline_sections: a section's fields as dotted rows of the same table (perception's groups),
// else one row saying "see below".
std::string FieldTable(const std::function<void(FieldVisitor&)>& visit, const std::string& prefix,
                       bool inline_sections = false);

// The names of the sections FieldTable documents, each with its table: what
// docs/scenario.md holds between <!-- fields: NAME --> and <!-- end fields -->.
std::vector<std::pair<std::string, std::string>> DocumentedFieldTables();

}  // namespace legi::scenario
