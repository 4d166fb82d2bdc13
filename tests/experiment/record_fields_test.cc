// The record's fields are declared once (experiment/record_fields.cc): result.json holds exactly
// the declared fields, trials.csv's columns are declared ones, and docs/records.md holds the
// tables and the header the declarations make.
#include "legi/experiment/record_fields.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "generated_docs.h"
#include "test_util.h"

namespace legi::experiment {
namespace {

class Keys : public RecordVisitor {
 public:
  std::set<std::string> present, all;
  void Field(const RecordField& f, bool is_present, const nlohmann::json&) override {
    EXPECT_TRUE(all.insert(f.key).second) << f.key << " declared twice";
    EXPECT_NE(std::string(f.meaning), "") << f.key << " has no meaning for the docs";
    if (is_present) present.insert(f.key);
  }
};

// A record's JSON is its declared fields: those present, no other
TEST(RecordFields, TheRecordHoldsTheDeclaredFieldsAndNoOther) {
  TrialRecord r;
  r.overload_triggered = true;  // `overload` is written only when it fired
  Keys keys;
  VisitRecord(r, keys);
  const nlohmann::json j = r.ToJson();
  std::set<std::string> written;
  for (const auto& [key, value] : j.items()) written.insert(key);
  EXPECT_EQ(written, keys.present);
  EXPECT_TRUE(written.count("overload"));
  EXPECT_FALSE(written.count("video"));  // none made
  Keys faults;
  VisitRecordFaults(r, faults);
  std::set<std::string> faults_written;
  for (const auto& [key, value] : j["faults"].items()) faults_written.insert(key);
  EXPECT_EQ(faults_written, faults.present);
  // trials.csv's columns are record fields, each once, in the declared order
  const std::vector<std::string> columns = TrialsCsvColumns();
  ASSERT_FALSE(columns.empty());
  EXPECT_EQ(columns.front(), "scenario");
  for (const std::string& c : columns) EXPECT_TRUE(keys.all.count(c)) << c;
  EXPECT_EQ(std::set<std::string>(columns.begin(), columns.end()).size(), columns.size());
}

// docs/records.md's tables are the ones the declarations make; LEGI_REGENERATE_DOCS=1 rewrites
// them in place (then review the diff)
TEST(RecordFields, TheDocsHoldTheDeclaredTables) {
  test::ExpectGeneratedSections(test::Source("docs/records.md"), DocumentedRecordTables(),
                                "build/tests/experiment/experiment_record_fields_test");
}

}  // namespace
}  // namespace legi::experiment
