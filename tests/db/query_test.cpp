// The user query: formats, and the guarantee that --where can read views and do nothing else.
#include "db/query.h"
#include "db/catalog.h"

#include "tests/db/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <sstream>

namespace chuteflow::db {
namespace {

namespace fs = std::filesystem;
using testing::file_hash;
using testing::sample_bulk;
using testing::sample_key;
using testing::sample_outputs;
using testing::ScratchDirectory;

class Query : public ::testing::Test {
 protected:
  void SetUp() override {
    Catalog catalog = Catalog::open(file_);
    for (const double theta : {22.0, 26.0}) {
      const ExecutionId id = catalog.begin_execution(sample_key("sample", static_cast<int>(theta)));
      StageOutputs outputs = sample_outputs();
      outputs.bulk = sample_bulk(theta);
      outputs.fit->runs = {id};
      outputs.predictions[0].compared_run = id;
      catalog.commit_stage(id, outputs);
    }
  }

  std::string query(std::string_view view, std::string_view where, QueryFormat format) {
    std::ostringstream out;
    run_query(file_, view, where, format, out);
    return out.str();
  }

  ScratchDirectory scratch_{"query"};
  fs::path file_ = scratch_.path() / "chuteflow.db";
};

TEST_F(Query, BulkAsCsvHasTheDocumentedColumnsAndFilters) {
  const std::string csv = query("bulk", "theta_deg > 24", QueryFormat::kCsv);
  std::istringstream lines(csv);
  std::string header, row, extra;
  std::getline(lines, header);
  std::getline(lines, row);
  EXPECT_FALSE(std::getline(lines, extra)) << csv;
  for (const char* column : {"run_id",
                             "flow_run_id",
                             "settle_run_id",
                             "scene_hash",
                             "status",
                             "theta_deg",
                             "theta_deg_err",
                             "layer_height",
                             "layer_height_err",
                             "e_n",
                             "e_n_err",
                             "I",
                             "I_err",
                             "phi",
                             "phi_err",
                             "mu",
                             "mu_err",
                             "n1_over_p",
                             "n1_over_p_err",
                             "n2_over_p",
                             "n2_over_p_err",
                             "box_x",
                             "box_z",
                             "particle_count"}) {
    std::string padded = ",";
    padded.append(header).append(",");
    std::string needle = ",";
    needle.append(column).append(",");
    EXPECT_NE(padded.find(needle), std::string::npos) << column;
  }
  EXPECT_EQ(row,
            "2,,,,steady,26.0,0.0,21.3,0.04,0.5,0.0,0.41,0.012,0.571,0.003,0.4877,0.002,0.02,"
            "0.01,0.11,0.008,20.0,20.0,8000");
}

TEST_F(Query, FitsAsJsonHaveOneRowPerParameter) {
  const auto rows = nlohmann::json::parse(query("fits", "run_id = 1", QueryFormat::kJson));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0]["law"], "mu");
  EXPECT_EQ(rows[0]["model"], "mk");
  EXPECT_EQ(rows[0]["parameter"], "mu_s");
  EXPECT_EQ(rows[0]["value"], 0.36);
  EXPECT_EQ(rows[0]["std_err"], 0.01);
  EXPECT_EQ(rows[3]["identifiable"], 0);
}

TEST_F(Query, EveryViewIsQueryableAsATable) {
  for (const std::string& view : query_views()) {
    const std::string table = query(view, "", QueryFormat::kTable);
    EXPECT_FALSE(table.empty()) << view;
  }
  const std::string runs = query("runs", "status = 'done'", QueryFormat::kTable);
  EXPECT_NE(runs.find("sample"), std::string::npos) << runs;
}

TEST_F(Query, TimeSeriesCarriesTimeNextToEachValue) {
  const auto rows = nlohmann::json::parse(
      query("time_series", "run_id = 1 AND series = 'flow' AND quantity = 'ke' AND i = 3",
            QueryFormat::kJson));
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0]["t"], 0.03);
  EXPECT_EQ(rows[0]["value"], 1.0 / 3.0 + std::sin(0.03));  // exact: stored and printed losslessly
}

TEST_F(Query, UnknownViewsAndTablesAreRefused) {
  EXPECT_THROW(query("execution", "", QueryFormat::kCsv), QueryRefusedError);
  EXPECT_THROW(query("sqlite_schema", "", QueryFormat::kCsv), QueryRefusedError);
}

TEST_F(Query, WhereCannotWriteOrEscapeTheExpression) {
  const std::string before = file_hash(file_);
  for (const char* where :
       {"1; DROP TABLE execution", "1); DROP TABLE execution; SELECT (1",
        "1) UNION SELECT * FROM bulk WHERE (1", "run_id = 1 -- comment",
        "run_id IN (SELECT id FROM execution)", "(SELECT count(*) FROM sqlite_schema) > 0",
        "run_id = (UPDATE execution SET status = 'done')", "1 /* c */",
        "load_extension('x') IS NULL", "'unterminated"}) {
    EXPECT_THROW(query("bulk", where, QueryFormat::kCsv), QueryRefusedError) << where;
  }
  EXPECT_EQ(file_hash(file_), before);
  EXPECT_NE(query("bulk", "status IN ('steady', 'failed') AND (theta_deg < 30)", QueryFormat::kCsv)
                .find("22.0"),
            std::string::npos);
  EXPECT_NE(query("runs", "message = 'a;b'", QueryFormat::kCsv).find("run_id"), std::string::npos);
}

TEST_F(Query, AQueryThatWouldBuildAHugeValueIsRefusedNamingTheWhereClause) {
  // randomblob(1e9) would take a gigabyte of memory; a user query may build at most 64 MiB.
  const std::string before = file_hash(file_);
  for (const std::string where : {"randomblob(1000000000) IS NULL", "zeroblob(2000000000) IS NULL"}) {
    std::ostringstream out;
    try {
      run_query(file_, "bulk", where, QueryFormat::kCsv, out, {std::chrono::seconds(20)});
      FAIL() << where << " returned";
    } catch (const QueryRefusedError& error) {
      EXPECT_THAT(std::string(error.what()), ::testing::HasSubstr("--where")) << where;
    }
  }
  EXPECT_EQ(file_hash(file_), before);
}

TEST_F(Query, AQueryThatRunsPastItsTimeLimitIsStopped) {
  // Never returns a row and never ends: without the limit the query runs forever.
  const std::string where =
      "EXISTS (WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c) "
      "SELECT 1 FROM c WHERE x < 0)";
  const std::string before = file_hash(file_);
  std::ostringstream out;
  const auto start = std::chrono::steady_clock::now();
  try {
    run_query(file_, "bulk", where, QueryFormat::kCsv, out, {std::chrono::milliseconds(200)});
    FAIL() << "the query returned";
  } catch (const QueryTimeLimitError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("time limit of 200 ms"), std::string::npos) << message;
    EXPECT_NE(message.find("view 'bulk'"), std::string::npos) << message;
  }
  // Stopped within 10 ms of virtual-machine steps after the deadline; 20 s leaves room for a
  // loaded machine and still fails a query that ignores the limit.
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20));
  EXPECT_TRUE(out.str().empty());
  EXPECT_EQ(file_hash(file_), before);
  EXPECT_THROW(run_query(file_, "bulk", "", QueryFormat::kCsv, out, {std::chrono::milliseconds(0)}),
               InvalidArgumentError);
}

TEST_F(Query, ALongExpressionIsQuotedShortInTheMessage) {
  const std::string where = "run_id = 1 AND " + std::string(100'000, '(');
  try {
    query("bulk", where, QueryFormat::kCsv);
    FAIL() << "accepted";
  } catch (const QueryRefusedError& error) {
    EXPECT_LT(std::string(error.what()).size(), 400u);
    EXPECT_NE(std::string(error.what()).find("unbalanced"), std::string::npos) << error.what();
  }
}

TEST_F(Query, FormatsAreParsedStrictly) {
  EXPECT_EQ(query_format_from_string("csv"), QueryFormat::kCsv);
  EXPECT_EQ(query_format_from_string("json"), QueryFormat::kJson);
  EXPECT_EQ(query_format_from_string("table"), QueryFormat::kTable);
  EXPECT_THROW(query_format_from_string("xml"), InvalidArgumentError);
}

TEST(QueryFile, AMissingOrForeignFileIsNotACatalog) {
  ScratchDirectory scratch("query-missing");
  std::ostringstream out;
  EXPECT_THROW(run_query(scratch.path() / "none.db", "bulk", "", QueryFormat::kCsv, out),
               NotACatalogError);
  std::ofstream(scratch.path() / "text.db") << "hello";
  EXPECT_THROW(run_query(scratch.path() / "text.db", "bulk", "", QueryFormat::kCsv, out),
               NotACatalogError);
}

}  // namespace
}  // namespace chuteflow::db
