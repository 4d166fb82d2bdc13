// The trial record's fields, each declared once (record_fields.cc): its key, its type and unit,
// what it means and its place in trials.csv. One visit lists them with the record's values; the
// visitors write result.json (TrialRecord::ToJson), trials.csv's columns and the tables of
// docs/records.md (which a test holds the file to).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "legi/experiment/trial.h"

namespace legi::experiment {

struct RecordField {
  const char* key;
  const char* type;     // type and unit, in the docs' words
  const char* meaning;  // what it says (markdown, for docs/records.md)
  int csv_column = 0;   // its column in trials.csv, from 1; 0: not there
};

class RecordVisitor {
 public:
  virtual ~RecordVisitor() = default;
  // a field with its value in this record; one not `present` is left out of the record
  virtual void Field(const RecordField& field, bool present, const nlohmann::json& value) = 0;
  void Field(const RecordField& field, const nlohmann::json& value) { Field(field, true, value); }
};

// result.json's fields, in the docs' order, with r's values
void VisitRecord(const TrialRecord& r, RecordVisitor& v);
// its `faults` block's
void VisitRecordFaults(const TrialRecord& r, RecordVisitor& v);

// trials.csv's columns from the record, in their order (the last, manipulating_leg_peak_effort,
// is computed from two of them and is not a record field)
std::vector<std::string> TrialsCsvColumns();

// What docs/records.md holds between <!-- fields: NAME --> and <!-- end fields -->, by NAME:
// `result.json` and `faults` (the tables) and `trials.csv` (the header).
std::vector<std::pair<std::string, std::string>> DocumentedRecordTables();

}  // namespace legi::experiment
