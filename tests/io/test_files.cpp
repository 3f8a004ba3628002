#include "cotrans/io/files.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "cotrans/io/scenario_yaml.hpp"
#include "cotrans/sim/scenario.hpp"

namespace cotrans {
namespace {

namespace fs = std::filesystem;

const std::string kPaper = COTRANS_SOURCE_DIR "/scenarios/paper.yaml";

std::string paperYaml() {
  std::ifstream f(kPaper);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// the paper's scenario with one top-level line replaced
std::string withLine(const std::string& key, const std::string& line) {
  return std::regex_replace(paperYaml(), std::regex("\n" + key + ":[^\n]*"), "\n" + line,
                            std::regex_constants::format_first_only);
}

// a fresh directory under the temporary directory, removed at the end of the test
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(fs::temp_directory_path() /
              ("cotrans_test_files_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void touch(const fs::path& p, const std::string& text = "x") {
  std::ofstream(p) << text;
}

std::vector<std::string> names(const fs::path& dir) {
  std::vector<std::string> n;
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    n.push_back(e.path().filename().string());
  std::sort(n.begin(), n.end());
  return n;
}

TEST(ScenarioName, PlainNamesAndUtf8AreAccepted) {
  for (const char* ok :
       {"paper", "four_agents", "run-2 (heavy)", "plaque \xc3\xa9t\xc3\xa9", "a.b", "\xe2\x82\xac"})
    EXPECT_EQ(nameProblem(ok), "") << ok;
}

TEST(ScenarioName, PathsControlCharactersAndBadUtf8AreRefused) {
  const std::string nul("a\0b", 3);
  for (const std::string& bad :
       {std::string(), std::string("../../x"), std::string("/abs/path"), std::string("a/b"),
        std::string("a\\b"), std::string(".."), std::string("."), std::string(".hidden"),
        std::string("x..y"), nul, std::string("a\nb"), std::string("a\tb"), std::string("a\x7f"),
        std::string("\xc2\x85"), std::string("\xff"), std::string("\xc3"), std::string("\xc0\xaf"),
        std::string("\xed\xa0\x80"), std::string(kMaxNameBytes + 1, 'a')})
    EXPECT_NE(nameProblem(bad), "") << bad;
  EXPECT_THROW(validateName("../x", "name"), std::invalid_argument);
  try {
    validateName("a/b", "scenario name");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("scenario name:"), std::string::npos) << e.what();
  }
}

TEST(ScenarioName, TheLoaderRefusesANameThatIsAPath) {
  for (const char* bad :
       {"name: ../../x", "name: /abs/path", "name: \"a\\nb\"", "name: \"a\\0b\""}) {
    try {
      loadScenarioString(withLine("name", bad), "bad.yaml");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("name"), std::string::npos) << e.what();
    }
  }
  // raw bytes that are not UTF-8: refused (by the YAML reader or by the name check)
  EXPECT_THROW(loadScenarioString(withLine("name", "name: a\xff\xfe"), "bad.yaml"), ScenarioError);
  // a scenario built in code goes through the same check
  ScenarioSpec spec = loadScenarioString(paperYaml(), "paper.yaml").spec();
  spec.name = "../up";
  EXPECT_THROW(buildScenario(spec, "code"), ScenarioError);
}

TEST(ScenarioSteps, StepCountsAreBoundedBeforeTheyAreRounded) {
  // duration / dt beyond an int (214748364.8 / 0.1 = 2^31): refused, naming duration
  try {
    loadScenarioString(withLine("duration", "duration: 214748364.8"), "long.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("duration"), std::string::npos) << e.what();
  }
  try {
    loadScenarioString(withLine("plant_dt", "plant_dt: 1.0e-7"), "fine.yaml");
    ADD_FAILURE() << "accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("plant_dt"), std::string::npos) << e.what();
  }
}

TEST(StrictNumbers, DecimalOnly) {
  double v = 0;
  EXPECT_TRUE(parseDecimal("0.5", v));
  EXPECT_EQ(v, 0.5);
  EXPECT_TRUE(parseDecimal("-2", v));
  EXPECT_EQ(v, -2.0);
  EXPECT_TRUE(parseDecimal("+1e-3", v));
  EXPECT_EQ(v, 1e-3);
  EXPECT_TRUE(parseDecimal(".5", v));
  EXPECT_TRUE(parseDecimal("5.", v));
  EXPECT_TRUE(parseDecimal("1E+20", v));
  EXPECT_EQ(v, 1e20);
  for (const char* bad :
       {"",  "nan", "NaN",    "inf", "-inf", "infinity", "0x10",  "0X1p3", "1e", "1e+",  ".",
        "-", "+",   "1.0abc", " 1",  "1 ",   "1,5",      "1e999", "--1",   "e5", "1.2.3"})
    EXPECT_FALSE(parseDecimal(bad, v)) << bad;
}

TEST(StrictNumbers, IntegersInRange) {
  long long v = 0;
  EXPECT_TRUE(parseInteger("3", 1, 5, v));
  EXPECT_EQ(v, 3);
  EXPECT_TRUE(parseInteger("+3", 1, 5, v));
  EXPECT_TRUE(parseInteger("-1", -1, 5, v));
  EXPECT_EQ(v, -1);
  for (const char* bad : {"", "0x10", "3.0", "99", "0", "1e2", "3 ", "nan", "99999999999999999999"})
    EXPECT_FALSE(parseInteger(bad, 1, 5, v)) << bad;
}

TEST(BoundedRead, RegularFilesWithinTheLimit) {
  TempDir d("read");
  touch(d.path() / "a.yaml", "hello");
  EXPECT_EQ(readBoundedFile(d.path() / "a.yaml", 100, "scenario file"), "hello");
  touch(d.path() / "big.yaml", std::string(101, 'x'));
  try {
    readBoundedFile(d.path() / "big.yaml", 100, "scenario file");
    ADD_FAILURE() << "read a file above the limit";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("big.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("limit"), std::string::npos) << e.what();
  }
}

TEST(BoundedRead, DevicesDirectoriesAndFifosAreRefused) {
  TempDir d("special");
  const fs::path fifo = d.path() / "fifo.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const fs::path& p : {fs::path("/dev/zero"), d.path(), fifo, d.path() / "missing.yaml"}) {
    try {
      readBoundedFile(p, kMaxScenarioFileBytes, "scenario file");
      ADD_FAILURE() << p << " was read";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    }
  }
  // the scenario loader goes through it: /dev/zero is refused at once
  EXPECT_THROW(loadScenarioFile("/dev/zero"), ScenarioError);
  EXPECT_THROW(loadScenarioFile(fifo.string()), ScenarioError);
}

TEST(AtomicWrite, CommitReplacesTheFileAndLeavesNoTemporary) {
  TempDir d("atomic");
  const fs::path p = d.path() / "summary.json";
  touch(p, "old");
  {
    AtomicFile f(p);
    f.stream() << "new";
    // until the commit the old file is what a reader sees
    std::ifstream in(p);
    std::string s;
    in >> s;
    EXPECT_EQ(s, "old");
    f.commit();
  }
  std::ifstream in(p);
  std::string s;
  in >> s;
  EXPECT_EQ(s, "new");
  EXPECT_EQ(names(d.path()), std::vector<std::string>{"summary.json"});
}

TEST(AtomicWrite, WithoutCommitNothingChanges) {
  TempDir d("abandon");
  const fs::path p = d.path() / "trajectory.csv";
  touch(p, "old");
  {
    AtomicFile f(p);
    f.stream() << "half a file";
  }
  std::ifstream in(p);
  std::string s;
  in >> s;
  EXPECT_EQ(s, "old");
  EXPECT_EQ(names(d.path()), std::vector<std::string>{"trajectory.csv"});
}

TEST(AtomicWrite, ADirectoryInTheWayIsAnErrorNamingThePath) {
  TempDir d("blocked");
  fs::create_directories(d.path() / "summary.json");
  try {
    writeFileAtomic(d.path() / "summary.json", "{}");
    ADD_FAILURE() << "wrote over a directory";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("summary.json"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_directory(d.path() / "summary.json"));
  EXPECT_EQ(names(d.path()), std::vector<std::string>{"summary.json"});
  EXPECT_THROW(writeFileAtomic(d.path() / "no" / "such" / "dir.json", "{}"), std::runtime_error);
}

TEST(OutputDir, CreatedWhenMissingAndEmptyIsFine) {
  TempDir d("create");
  const fs::path out = d.path() / "a" / "b";
  EXPECT_TRUE(prepareOutputDir(out, false, "--out").empty());
  EXPECT_TRUE(fs::is_directory(out));
  EXPECT_TRUE(fs::is_empty(out));  // the write probe is gone
  EXPECT_TRUE(prepareOutputDir(out, false, "--out").empty());
}

TEST(OutputDir, ANonEmptyDirectoryIsRefusedWithoutOverwrite) {
  TempDir d("nonempty");
  touch(d.path() / "summary.json");
  try {
    prepareOutputDir(d.path(), false, "--out");
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("--out"), std::string::npos) << m;
    EXPECT_NE(m.find("--overwrite"), std::string::npos) << m;
    EXPECT_NE(m.find("not empty"), std::string::npos) << m;
  }
  EXPECT_TRUE(fs::exists(d.path() / "summary.json"));
}

TEST(OutputDir, OverwriteRemovesOurOutputsOnly) {
  TempDir d("overwrite");
  const fs::path& o = d.path();
  for (const char* f :
       {"summary.json", "trajectory.csv", "solves.csv", "scenario.yaml", "plot_run.py",
        "errors_agent1.png", "inputs_agent12.png", "object_states.png", "path_top.png",
        "margins.png", "render_frames.csv", "render_run.py", "plans.csv", "view.html",
        ".summary.json.tmp-123-4", "notes.txt", "my_plot.png", "errors_agentX.png"})
    touch(o / f);
  fs::create_directories(o / "render" / "frames");
  touch(o / "render" / "keyframe_0.png");
  touch(o / "render" / "run.mp4");
  touch(o / "render" / "frames" / "frame_00001.png");
  fs::create_directories(o / "data");
  touch(o / "data" / "summary.json");
  const std::vector<fs::path> removed = prepareOutputDir(o, true, "--out");
  EXPECT_EQ(removed.size(), 20u);  // 15 files, 3 in render/, render/frames/ and render/
  EXPECT_EQ(names(o),
            (std::vector<std::string>{"data", "errors_agentX.png", "my_plot.png", "notes.txt"}));
  EXPECT_TRUE(fs::exists(o / "data" / "summary.json"));  // not ours: a subdirectory
}

TEST(OutputDir, RenderDirectoryWithForeignFilesIsKept) {
  TempDir d("render");
  fs::create_directories(d.path() / "render");
  touch(d.path() / "render" / "run.gif");
  touch(d.path() / "render" / "mine.txt");
  prepareOutputDir(d.path(), true, "--out");
  EXPECT_EQ(names(d.path() / "render"), std::vector<std::string>{"mine.txt"});
}

TEST(OutputDir, AnOutputNameTakenByADirectoryIsRefusedBeforeTheRun) {
  TempDir d("taken");
  fs::create_directories(d.path() / "summary.json");
  try {
    prepareOutputDir(d.path(), true, "--out");
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("summary.json"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_directory(d.path() / "summary.json"));
}

TEST(OutputDir, AFileOrAnUncreatableOrUnwritablePathIsRefused) {
  TempDir d("bad");
  touch(d.path() / "file");
  EXPECT_THROW(prepareOutputDir(d.path() / "file", false, "--out"), std::invalid_argument);
  EXPECT_THROW(prepareOutputDir(d.path() / "file" / "sub", false, "--out"), std::invalid_argument);
  EXPECT_THROW(prepareOutputDir("/proc/cotrans_no_such_dir", false, "--out"),
               std::invalid_argument);
  if (::geteuid() != 0) {  // root writes anywhere
    const fs::path ro = d.path() / "ro";
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_THROW(prepareOutputDir(ro, false, "--out"), std::invalid_argument);
    fs::permissions(ro, fs::perms::owner_all);
  }
}

}  // namespace
}  // namespace cotrans
