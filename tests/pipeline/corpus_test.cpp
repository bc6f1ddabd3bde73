// A corpus of bad inputs, generated and hand-written, tried against the real executables and a
// real catalog: workflow files mutated field by field and byte by byte, stage command lines and
// request files, user queries, damaged catalog files. Every case must end with a non-zero exit
// (no signal, within its time limit), an error that names the file, field or option it is about,
// and the real catalog byte for byte as it was (sha256), with no file created beside it.
// Labelled `corpus` (and `slow`: one process per case, minutes on 2 cores).
#include "db/sha256.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace chuteflow {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

const char* kBaseWorkflow = R"({
  "name": "tiny",
  "description": "corpus base",
  "scene": {"box_x": 6, "box_z": 6, "particle_count": 200, "seed": 3,
            "contact": {"young_modulus_pa": 1.0e5, "restitution": 0.5, "friction": 0.5},
            "insertion": {"height": 40}, "settle": {"max_time": 100}},
  "flow": {"theta_deg": 24, "duration": 20, "output_interval": 0.1, "profile_interval": 0.5,
           "checkpoint_interval": 2},
  "sample": {"steady": {"relative_tolerance": 0.1}},
  "studies": [{"name": "angles", "vary": {"flow.theta_deg": [24, 25]}}],
  "fits": [{"name": "all", "where": "theta_deg <= 38", "models": ["mk"]}],
  "predictions": [{"laws": "all/mk", "theta_deg": {"from": 22, "to": 26, "step": 2},
                   "options": {"settled_height": 10}}],
  "report": {"enabled": false}
})";

/// One bad input: a command line (binary in CHUTEFLOW_BIN_DIR, arguments) and the words its error
/// must contain: the file, field or option, so that the user knows what to change.
struct Case {
  std::string name;
  std::vector<std::string> argv;
  std::vector<std::string> must_mention;
  std::chrono::seconds limit{60};
};

struct Outcome {
  bool timed_out = false;
  int signal = 0;
  int exit_code = 0;
  std::string output;  // stdout and stderr
};

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

std::string file_hash(const fs::path& file) { return db::sha256_hex(read_text(file)); }

/// Runs argv in `directory` with stdout and stderr to `log`; kills it past `limit`.
Outcome run(const std::vector<std::string>& argv, const fs::path& directory, const fs::path& log,
            std::chrono::seconds limit) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addchdir_np(&actions, directory.c_str());
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> args;
  for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  // Its own process group, so that a hang is killed with every process it started.
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attributes, 0);
  pid_t pid = -1;
  Outcome outcome;
  const int spawned = posix_spawn(&pid, args[0], &actions, &attributes, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  if (spawned != 0) {
    outcome.exit_code = 127;
    return outcome;
  }
  const auto deadline = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      outcome.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!outcome.timed_out) {
    if (WIFSIGNALED(status)) outcome.signal = WTERMSIG(status);
    if (WIFEXITED(status)) outcome.exit_code = WEXITSTATUS(status);
  }
  outcome.output = read_text(log);
  return outcome;
}

std::set<std::string> listing(const fs::path& directory) {
  std::set<std::string> names;
  for (const auto& entry : fs::recursive_directory_iterator(directory)) {
    names.insert(fs::relative(entry.path(), directory).string());
  }
  return names;
}

/// The last key of a JSON pointer, as a user would look for it in a message ("theta_deg" of
/// "/flow/theta_deg"; the parent's key for an array element).
std::string last_key(const Json::json_pointer& pointer) {
  Json::json_pointer p = pointer;
  while (!p.empty()) {
    const std::string back = p.back();
    if (back.empty() || back.find_first_not_of("0123456789") != std::string::npos) return back;
    p.pop_back();
  }
  return "";
}

/// Every leaf and every object of the document, by JSON pointer.
void walk(const Json& value, const Json::json_pointer& at, std::vector<Json::json_pointer>& leaves,
          std::vector<Json::json_pointer>& objects) {
  if (value.is_object()) {
    objects.push_back(at);
    for (const auto& [key, child] : value.items()) walk(child, at / key, leaves, objects);
  } else if (value.is_array()) {
    leaves.push_back(at);
    for (std::size_t i = 0; i < value.size(); ++i) walk(value[i], at / i, leaves, objects);
  } else {
    leaves.push_back(at);
  }
}

/// Values of another JSON type than `original`, each invalid where `original` stands.
std::vector<Json> wrong_types(const Json& original) {
  std::vector<Json> values;
  if (!original.is_string()) values.push_back("not a value");
  if (!original.is_number()) values.push_back(17.5);
  if (!original.is_boolean()) values.push_back(true);
  if (!original.is_array()) values.push_back(Json::array({1, "x"}));
  if (!original.is_object()) values.push_back(Json::object({{"x", 1}}));
  values.push_back(nullptr);
  return values;
}

class Corpus : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("chuteflow-corpus-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "work");
    fs::create_directories(dir_ / "logs");
    // The real catalog: the base workflow's settle stage, as a user's first run leaves it.
    Json settle_only = Json::parse(kBaseWorkflow);
    settle_only["stages"] = {"settle"};
    settle_only.erase("fits");
    settle_only.erase("predictions");
    write_text(dir_ / "work" / "settle.json", settle_only.dump(2));
    const Outcome made = run({bin("chuteflow"), "run", "settle.json", "--catalog", "real.db"},
                             dir_ / "work", dir_ / "logs" / "setup.log", std::chrono::seconds(600));
    ASSERT_EQ(made.exit_code, 0) << made.output;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static std::string bin(const std::string& name) { return CHUTEFLOW_BIN_DIR "/" + name; }

  /// A file the case reads, written into the work folder.
  std::string input(const std::string& name, const std::string& text) {
    write_text(dir_ / "work" / name, text);
    written_.insert(name);
    return name;
  }

  void add(Case c) { cases_.push_back(std::move(c)); }

  void add_workflow(const std::string& name, const std::string& text,
                    std::vector<std::string> mention) {
    const std::string file = input("bad-" + std::to_string(cases_.size()) + ".json", text);
    mention.insert(mention.begin(), file);
    add({name, {bin("chuteflow"), "run", file, "--catalog", "real.db"}, mention});
  }

  void generate_workflow_mutations();
  void generate_text_mutations();
  void generate_hand_written();
  void generate_command_lines();
  void generate_request_mutations();
  void generate_queries();
  void generate_catalog_files();

  /// Runs every case; returns the failures, one line each. A case that changed the catalog or
  /// created a file is undone before the next one.
  std::vector<std::string> run_all() {
    const fs::path work = dir_ / "work";
    const std::string pristine = file_hash(work / "real.db");
    fs::copy_file(work / "real.db", dir_ / "pristine.db");
    std::vector<std::string> failures;
    for (std::size_t i = 0; i < cases_.size(); ++i) {
      const Case& c = cases_[i];
      const std::set<std::string> before = listing(work);
      const Outcome outcome =
          run(c.argv, work, dir_ / "logs" / ("case-" + std::to_string(i) + ".log"), c.limit);
      std::string problem;
      if (outcome.timed_out) {
        problem = "hang (killed after " + std::to_string(c.limit.count()) + " s)";
      } else if (outcome.signal != 0) {
        problem = "crash (signal " + std::to_string(outcome.signal) + ")";
      } else if (outcome.exit_code == 0) {
        problem = "accepted (exit 0)";
      } else {
        for (const std::string& word : c.must_mention) {
          if (outcome.output.find(word) == std::string::npos) {
            problem = "vague: does not name '" + word + "'";
            break;
          }
        }
        if (problem.empty() && outcome.output.size() > 4000) {
          problem = "the message is " + std::to_string(outcome.output.size()) + " bytes long";
        }
      }
      bool undo = false;
      if (file_hash(work / "real.db") != pristine) {
        problem += " ; the catalog changed";
        undo = true;
      }
      std::vector<std::string> created;
      for (const std::string& name : listing(work)) {
        if (!before.contains(name) && !name.starts_with("real.db-")) created.push_back(name);
      }
      if (!created.empty()) problem += " ; created " + created.front();
      if (undo || !created.empty()) {
        for (auto it = created.rbegin(); it != created.rend(); ++it) fs::remove_all(work / *it);
        fs::copy_file(dir_ / "pristine.db", work / "real.db", fs::copy_options::overwrite_existing);
        fs::remove(work / "real.db-wal");
        fs::remove(work / "real.db-shm");
      }
      if (!problem.empty()) {
        std::string first_line = outcome.output.substr(0, outcome.output.find('\n'));
        if (first_line.size() > 200) first_line = first_line.substr(0, 200) + "...";
        failures.push_back(c.name + ": " + problem + " | " + first_line);
      }
    }
    return failures;
  }

  static fs::path dir_;
  std::vector<Case> cases_;
  std::set<std::string> written_;
};

fs::path Corpus::dir_;

void Corpus::generate_workflow_mutations() {
  const Json base = Json::parse(kBaseWorkflow);
  std::vector<Json::json_pointer> leaves;
  std::vector<Json::json_pointer> objects;
  walk(base, Json::json_pointer(), leaves, objects);
  for (const Json::json_pointer& leaf : leaves) {
    // The study's vary overrides flow.theta_deg: any value there is not used, so not wrong.
    if (leaf.to_string() == "/flow/theta_deg") continue;
    const std::string key = last_key(leaf);
    for (const Json& value : wrong_types(base.at(leaf))) {
      Json mutated = base;
      mutated[leaf] = value;
      add_workflow("type " + leaf.to_string() + " = " + value.dump(), mutated.dump(2), {key});
    }
    if (base.at(leaf).is_number()) {
      for (const double absurd : {-1.0e308, 1.0e308, -1.0}) {
        Json mutated = base;
        mutated[leaf] = absurd;
        add_workflow("value " + leaf.to_string() + " = " + Json(absurd).dump(), mutated.dump(2),
                     {key});
      }
      // A literal that overflows a double, written as text.
      Json mutated = base;
      mutated[leaf] = "@OVERFLOW@";
      std::string text = mutated.dump(2);
      text.replace(text.find("\"@OVERFLOW@\""), 12, "1e999");
      add_workflow("overflow " + leaf.to_string(), text, {key});
    }
  }
  for (const Json::json_pointer& object : objects) {
    Json mutated = base;
    mutated[object]["settled_heigth"] = 10;
    add_workflow("unknown key in " + object.to_string(), mutated.dump(2), {"settled_heigth"});
    // The object's first key again, later in the same object.
    if (!base.at(object).empty()) {
      std::string text = base.at(object).dump();
      const std::string first_key = base.at(object).begin().key();
      const std::string duplicate =
          "\"" + first_key + "\": " + base.at(object).begin().value().dump() + ", ";
      Json holder = base;
      holder[object] = "@DUP@";
      std::string whole = holder.dump(2);
      text.insert(1, duplicate);
      whole.replace(whole.find("\"@DUP@\""), 7, text);
      add_workflow("duplicate key " + object.to_string() + "/" + first_key, whole, {first_key});
    }
  }
}

void Corpus::generate_text_mutations() {
  const std::string text = Json::parse(kBaseWorkflow).dump(2);
  for (std::size_t cut = 0; cut < text.size(); cut += text.size() / 40) {
    add_workflow("truncated at " + std::to_string(cut), text.substr(0, cut), {});
  }
  for (const std::size_t depth : {1000u, 100000u}) {
    add_workflow("nested arrays " + std::to_string(depth),
                 std::string(depth, '[') + std::string(depth, ']'), {});
    Json holder = Json::parse(kBaseWorkflow);
    holder["description"] = "@DEEP@";
    std::string deep = holder.dump(2);
    deep.replace(deep.find("\"@DEEP@\""), 8, std::string(depth, '[') + std::string(depth, ']'));
    add_workflow("description nested " + std::to_string(depth), deep, {"description"});
    holder = Json::parse(kBaseWorkflow);
    holder["scene"]["seed"] = "@DEEP@";
    deep = holder.dump(2);
    std::string objects;
    for (std::size_t i = 0; i < depth; ++i) objects += "{\"a\":";
    objects += "1" + std::string(depth, '}');
    deep.replace(deep.find("\"@DEEP@\""), 8, objects);
    add_workflow("scene.seed nested objects " + std::to_string(depth), deep, {"seed"});
  }
  for (const std::string& garbage :
       {std::string(), std::string(" "), std::string("null"), std::string("[]"),
        std::string("17"), std::string("\"text\""), std::string("{"), std::string("}"),
        std::string("{]"), std::string("\xff\xfe"), std::string("{\"name\": \"\xff\"}"),
        std::string("{\"a\":1}{\"b\":2}"), std::string("\x00\x01\x02", 3)}) {
    add_workflow("document " + Json(garbage).dump(-1, ' ', false, Json::error_handler_t::replace),
                 garbage, {});
  }
  std::string nul = text;
  nul.insert(nul.find("tiny") + 2, std::string(1, '\0'));
  add_workflow("NUL byte in the name", nul, {});
}

void Corpus::generate_hand_written() {
  const Json base = Json::parse(kBaseWorkflow);
  const auto with = [&](const std::string& path, const Json& value) {
    Json mutated = base;
    mutated[Json::json_pointer(path)] = value;
    return mutated.dump(2);
  };
  add_workflow("name ../", with("/name", "../../../escape"), {"name"});
  add_workflow("name empty", with("/name", ""), {"name"});
  add_workflow("name 100 kB", with("/name", std::string(100'000, 'n')), {"name"});
  add_workflow("name with a slash", with("/name", "a/b"), {"name"});
  add_workflow("report.output outside",
               with("/report", {{"enabled", true}, {"output", "../../etc/x"}}),
               {"report.output"});
  add_workflow("prediction option typo", with("/predictions/0/options", {{"settled_heigth", 10}}),
               {"settled_heigth"});
  add_workflow("prediction height negative", with("/predictions/0/options/settled_height", -10),
               {"settled_height"});
  add_workflow("prediction height zero", with("/predictions/0/options/settled_height", 0),
               {"settled_height"});
  add_workflow("prediction height string", with("/predictions/0/options/settled_height", "10"),
               {"settled_height"});
  add_workflow("fit where injection", with("/fits/0/where", "1=1; DROP TABLE runs"), {"where"});
  add_workflow("fit where unknown column", with("/fits/0/where", "no_such_column > 1"),
               {"where"});
  add_workflow("fit where unbalanced", with("/fits/0/where", "(theta_deg > 1"), {"where"});
  add_workflow("fit options type", with("/fits/0/options", {{"loss", 17}}), {"options"});
  add_workflow("vary 20000 angles",
               with("/studies/0/vary/flow.theta_deg", Json(std::vector<double>(20000, 24.0))),
               {"theta_deg"});
  add_workflow("vary range of 1e9 values",
               with("/studies/0/vary/flow.theta_deg", {{"from", 0}, {"to", 1e9}, {"step", 1}}),
               {"theta_deg"});
  add_workflow("vary a key path into a number", with("/studies/0/vary", {{"scene.box_x.foo", {1}}}),
               {"scene.box_x.foo"});
  add_workflow("vary a pointer path", with("/studies/0/vary", {{"flow.~2", {1}}}), {"flow.~2"});
  add_workflow("vary an unknown root", with("/studies/0/vary", {{"nothing.x", {1}}}),
               {"nothing.x"});
  add_workflow("vary empty list", with("/studies/0/vary/flow.theta_deg", Json::array()),
               {"theta_deg"});
  add_workflow("young modulus 1e308", with("/scene/contact/young_modulus_pa", 1e308),
               {"young_modulus_pa"});
  add_workflow("kinetic energy threshold 1e308",
               with("/scene/settle", {{"max_time", 100}, {"kinetic_energy_threshold", 1e308}}),
               {"kinetic_energy_threshold"});
  add_workflow("output interval 1e308", with("/flow/output_interval", 1e308), {"output_interval"});
  add_workflow("particle count 1e12", with("/scene/particle_count", 1e12), {"particle_count"});
  add_workflow("studies twice", [&] {
    std::string text = base.dump(2);
    text.insert(text.find("\"studies\""), "\"studies\": [],\n  ");
    return text;
  }(), {"studies"});
  add_workflow("unknown stage", with("/stages", {"settle", "fly"}), {"stages"});
  add({"a folder as the workflow", {bin("chuteflow"), "run", ".", "--catalog", "real.db"}, {"."}});
  add({"a missing workflow", {bin("chuteflow"), "run", "none.json", "--catalog", "real.db"},
       {"none.json"}});
}

void Corpus::generate_command_lines() {
  const std::string flow = bin("flow");
  const std::string sample = bin("sample");
  const std::string predict = bin("predict");
  const std::string settle = bin("settle");
  const std::string fit = bin("fit");
  for (const char* settled : {"99999999999999999999", "-1", "0", "abc", "", "1e3", "12345678"}) {
    add({std::string("flow --settled ") + settled,
         {flow, "--settled", settled, "--catalog", "real.db"},
         {"--settled"}});
  }
  for (const char* value : {"-10", "0", "nan", "inf", "1e308", "x"}) {
    add({std::string("predict --settled-height ") + value,
         {predict, "--laws", "patro2024", "--theta", "26", "--settled-height", value, "--catalog",
          "real.db"},
         {"--settled-height"}});
  }
  for (const char* value : {"-5", "91", "nan", "x", "1e999"}) {
    add({std::string("predict --theta ") + value,
         {predict, "--laws", "patro2024", "--theta", value, "--catalog", "real.db"},
         {"--theta"}});
  }
  for (const char* value : {"-1", "0", "100000", "x"}) {
    add({std::string("flow --threads ") + value,
         {flow, "--settled", "1", "--threads", value, "--catalog", "real.db"},
         {"--threads"}});
  }
  for (const char* value : {"-1", "0", "nan", "1e308"}) {
    add({std::string("flow --duration ") + value,
         {flow, "--settled", "1", "--duration", value, "--catalog", "real.db"},
         {"--duration"}});
  }
  add({"sample --flow missing", {sample, "--flow", "424242", "--catalog", "real.db"}, {"--flow"}});
  add({"fit --model bad", {fit, "--model", "xyz", "--catalog", "real.db"}, {"--model"}});
  add({"predict --laws missing fit", {predict, "--laws", "999", "--theta", "26", "--catalog",
                                      "real.db"},
       {"--laws"}});
  add({"settle on a missing config", {settle, "--config", "none.json", "--catalog", "new.db"},
       {"none.json"}});
  add({"settle on a bad config",
       {settle, "--config", input("scene-bad.json", "{\"box_x\": -1}"), "--catalog", "new.db"},
       {"box_x"}});
  add({"predict rejected on a new catalog",
       {predict, "--laws", "patro2024", "--theta", "-5", "--catalog", "new.db"},
       {"--theta"}});
  add({"status of a missing workflow", {bin("chuteflow"), "status", "none.json"}, {"none.json"}});
  add({"unknown subcommand", {bin("chuteflow"), "fly"}, {"fly"}});
  add({"unknown option", {flow, "--settle", "1"}, {"--settle"}});
  for (const char* stage : {"settle", "flow", "sample", "fit", "predict"}) {
    // A request file for each stage, with its config replaced by wrong types.
    for (const char* request : {"{}", "[]", "{\"stage\": 17}", "{\"stage\": \"fly\"}",
                                "{\"stage\": \"flow\", \"config\": 3}", "{\"stage\": \"flow\", "
                                "\"config\": {}, \"upstream\": 5}", "not json"}) {
      const std::string file =
          input("request-" + std::to_string(cases_.size()) + ".json", request);
      add({std::string(stage) + " --request " + request,
           {bin(stage), "--request", file, "--catalog", "real.db"},
           {file}});
    }
  }
}

void Corpus::generate_request_mutations() {
  // The request files the runner wrote for the real catalog's settle, each field given a wrong
  // type: what the stage-request reader meets in a hand-edited or damaged request.
  const fs::path requests = dir_ / "work" / "real.db.runs" / "tiny" / "requests";
  for (const auto& entry : fs::directory_iterator(requests)) {
    const Json request = Json::parse(read_text(entry.path()));
    const std::string stage = request.at("stage");
    std::vector<Json::json_pointer> leaves;
    std::vector<Json::json_pointer> objects;
    walk(request, Json::json_pointer(), leaves, objects);
    for (const Json::json_pointer& leaf : leaves) {
      for (const Json& value : wrong_types(request.at(leaf))) {
        Json mutated = request;
        mutated[leaf] = value;
        const std::string file =
            input("request-" + std::to_string(cases_.size()) + ".json", mutated.dump(2));
        add({stage + " request " + leaf.to_string() + " = " + value.dump(),
             {bin(stage), "--request", file, "--catalog", "real.db"},
             {file}});
      }
    }
  }
}

void Corpus::generate_queries() {
  const std::string chuteflow = bin("chuteflow");
  for (const char* where :
       {"1; DROP TABLE execution", "1); DROP TABLE execution; SELECT (1", "run_id = 1 -- x",
        "(SELECT count(*) FROM sqlite_schema) > 0", "load_extension('x') IS NULL",
        "'unterminated", "no_such_column = 1", "run_id = (UPDATE execution SET status = 'done')",
        "EXISTS (WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x+1 FROM c) SELECT 1 FROM c "
        "WHERE x<0)",
        "randomblob(1000000000) IS NULL", "1 /* c */", "zeroblob(2000000000) IS NULL"}) {
    add({std::string("query --where ") + where,
         {chuteflow, "query", "runs", "--where", where, "--catalog", "real.db", "--time-limit",
          "3"},
         {"--where"}});
  }
  add({"query an unknown view", {chuteflow, "query", "execution", "--catalog", "real.db"},
       {"execution"}});
  add({"query a bad format", {chuteflow, "query", "runs", "--format", "xml", "--catalog",
                              "real.db"},
       {"xml"}});
  add({"query a missing catalog", {chuteflow, "query", "runs", "--catalog", "none.db"},
       {"none.db"}});
}

void Corpus::generate_catalog_files() {
  const fs::path work = dir_ / "work";
  const std::string real = read_text(work / "real.db");
  std::vector<std::pair<std::string, std::string>> damaged = {
      {"empty", ""}, {"text", "hello"}, {"header only", real.substr(0, 100)},
      {"half", real.substr(0, real.size() / 2)}};
  for (std::size_t offset : {100u, 4096u, 8192u, 12288u}) {
    std::string bytes = real;
    if (offset + 4096 <= bytes.size()) bytes.replace(offset, 4096, std::string(4096, '\xa5'));
    damaged.emplace_back("page at " + std::to_string(offset) + " overwritten", bytes);
  }
  for (const auto& [what, bytes] : damaged) {
    const std::string file = input("damaged-" + std::to_string(cases_.size()) + ".db", bytes);
    add({"catalog " + what + " (run)",
         {bin("chuteflow"), "run", input("good.json", Json::parse(kBaseWorkflow).dump(2)),
          "--catalog", file},
         {file}});
    add({"catalog " + what + " (query)", {bin("chuteflow"), "query", "runs", "--catalog", file},
         {file}});
  }
}

TEST_F(Corpus, EveryBadInputIsRefusedClearlyAndTheCatalogIsUnchanged) {
  generate_workflow_mutations();
  generate_text_mutations();
  generate_hand_written();
  generate_command_lines();
  generate_request_mutations();
  generate_queries();
  generate_catalog_files();
  ASSERT_GE(cases_.size(), 500u);
  const std::vector<std::string> failures = run_all();
  std::ostringstream report;
  for (const std::string& failure : failures) report << "  " << failure << "\n";
  EXPECT_TRUE(failures.empty()) << failures.size() << " of " << cases_.size()
                                << " cases failed:\n"
                                << report.str();
}

}  // namespace
}  // namespace chuteflow
