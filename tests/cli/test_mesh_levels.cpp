// The command line's several resolutions (-l 9,11; -e 4%,2%: one mesh per level, each the
// mesh of a separate run), its pictures (--picture, --cut) and its progress display (a real
// progress line on a terminal, through script(1); no control characters elsewhere).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "support/run_cli.hpp"

namespace tetpress::testing {
namespace {

const std::string data_dir = TETPRESS_DATA_DIR;
const std::string spot = std::string(TETPRESS_SOURCE_DIR) + "/examples/spot.obj";

// The width and height of a PNG from its IHDR chunk (big-endian, bytes 16..23).
std::pair<uint32_t, uint32_t> png_size(const std::string& bytes) {
  const auto word = [&](std::size_t at) {
    uint32_t value = 0;
    for (std::size_t k = 0; k < 4; ++k) value = (value << 8) | static_cast<unsigned char>(bytes.at(at + k));
    return value;
  };
  return {word(16), word(20)};
}

TEST(MeshLevels, EachLevelIsTheMeshOfASeparateRun) {
  const ScratchDir dir("levels");
  const ProcessResult several =
      run_tetpress({spot, "-o", dir.file("out.msh").string(), "-l", "11,9", "--report", dir.file("r.json").string()});
  ASSERT_EQ(several.exit_status, 0) << several.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("out.msh")));
  EXPECT_NE(several.err.find("tetpress: 2 levels in"), std::string::npos) << several.err;
  const nlohmann::json report = nlohmann::json::parse(slurp(dir.file("r.json")));
  ASSERT_EQ(report["levels"].size(), 2u);
  int64_t tets = 0;
  for (const int level : {9, 11}) {
    const auto& entry = report["levels"][level == 9 ? 0 : 1];
    EXPECT_EQ(entry["options"]["global_level"], level);
    EXPECT_EQ(entry["options"]["output"], dir.file("out.l" + std::to_string(level) + ".msh").string());
    EXPECT_EQ(entry["quality"]["inverted"], 0);
    tets += entry["quality"]["tets"].get<int64_t>();
    const auto alone = dir.file("alone" + std::to_string(level) + ".msh");
    ASSERT_EQ(run_tetpress({spot, "-o", alone.string(), "-l", std::to_string(level), "-q"}).exit_status, 0);
    EXPECT_EQ(slurp(dir.file("out.l" + std::to_string(level) + ".msh")), slurp(alone)) << "level " << level;
  }
  EXPECT_EQ(report["tets"], tets);
  EXPECT_TRUE(report.contains("input"));
}

// Without thin-part refinement the grid of each level is the previous level's refined further
// (refine_bmt): still the grid of a separate run. (Levels 8 and 10: spot's medial radii made
// the criterion non-monotone there, which is why thin parts build each level's own grid.)
TEST(MeshLevels, RefinedGridsAreTheGridsOfSeparateRuns) {
  const ScratchDir dir("levels-grid");
  for (const char* stage : {"grid", "finish"}) {
    const ProcessResult several = run_tetpress({spot, "-o", dir.file("g.msh").string(), "-l", "8,10,12",
                                                "--feature-levels", "0", "--stop-after", stage, "-q"});
    ASSERT_EQ(several.exit_status, 0) << several.err;
    for (const char* level : {"8", "10", "12"}) {
      ASSERT_EQ(run_tetpress({spot, "-o", dir.file("alone.msh").string(), "-l", level, "--feature-levels", "0",
                              "--stop-after", stage, "-q"})
                    .exit_status,
                0);
      EXPECT_EQ(slurp(dir.file(std::string("g.l") + level + ".msh")), slurp(dir.file("alone.msh")))
          << stage << " level " << level;
    }
  }
}

TEST(MeshLevels, EdgeLengthsOfSeveralRegions) {
  const ScratchDir dir("levels-e");
  const std::string input = data_dir + "/multi/boxes_sphere/boxes_sphere.msh";
  const ProcessResult several = run_tetpress({input, "-o", dir.file("out.vtu").string(), "-e", "8%,4%", "-q"});
  ASSERT_EQ(several.exit_status, 0) << several.err;
  int found = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("out.l", 0) != 0) continue;
    ++found;
    const std::string level = name.substr(5, name.size() - 9);  // out.lNN.vtu
    const auto alone = dir.file("alone.vtu");
    ASSERT_EQ(run_tetpress({input, "-o", alone.string(), "-l", level, "-q"}).exit_status, 0);
    EXPECT_EQ(slurp(entry.path()), slurp(alone)) << name;
  }
  EXPECT_EQ(found, 2);
}

TEST(MeshLevels, RefusesTwoResolutionsOfOneLevelAndMixedOptions) {
  const ScratchDir dir("levels-bad");
  const ProcessResult same = run_tetpress({spot, "-o", dir.file("out.msh").string(), "-l", "9,9"});
  EXPECT_EQ(same.exit_status, 2);
  EXPECT_NE(same.err.find("same level 9"), std::string::npos) << same.err;
  const ProcessResult mixed = run_tetpress({spot, "-o", dir.file("out.msh").string(), "-l", "9", "-e", "2%"});
  EXPECT_EQ(mixed.exit_status, 2) << mixed.err;
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(MeshPicture, PngAndSvgForOneAndSeveralLevels) {
  const ScratchDir dir("picture");
  const ProcessResult png =
      run_tetpress({spot, "-o", dir.file("out.msh").string(), "-l", "10", "--picture", dir.file("p.png").string(), "-q"});
  ASSERT_EQ(png.exit_status, 0) << png.err;
  const std::string bytes = slurp(dir.file("p.png"));
  ASSERT_GT(bytes.size(), 24u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  EXPECT_EQ(png_size(bytes), std::make_pair(1600u, 1000u));

  const ProcessResult svg = run_tetpress({data_dir + "/multi/boxes_sphere/boxes_sphere.msh", "-o",
                                          dir.file("b.msh").string(), "-l", "9,10", "--picture",
                                          dir.file("b.svg").string(), "--cut", "y=0", "-q"});
  ASSERT_EQ(svg.exit_status, 0) << svg.err;
  for (const char* name : {"b.l9.svg", "b.l10.svg"}) {
    const std::string text = slurp(dir.file(name));
    EXPECT_EQ(text.rfind("<?xml", 0), 0u) << name;
    EXPECT_NE(text.find("<svg"), std::string::npos) << name;
  }
}

TEST(MeshPicture, BadPictureOptionsAreRefusedBeforeMeshing) {
  const ScratchDir dir("picture-bad");
  const auto run = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> args{spot, "-o", dir.file("out.msh").string(), "-l", "8"};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_tetpress(args);
  };
  const ProcessResult gif = run({"--picture", dir.file("p.gif").string()});
  EXPECT_EQ(gif.exit_status, 2);
  EXPECT_NE(gif.err.find("p.gif"), std::string::npos) << gif.err;
  const ProcessResult axis = run({"--picture", dir.file("p.png").string(), "--cut", "w"});
  EXPECT_EQ(axis.exit_status, 2);
  EXPECT_NE(axis.err.find("--cut w"), std::string::npos) << axis.err;
  const ProcessResult value = run({"--picture", dir.file("p.png").string(), "--cut", "z=abc"});
  EXPECT_EQ(value.exit_status, 2);
  const ProcessResult folder = run({"--picture", (dir.path() / "missing" / "p.png").string()});
  EXPECT_EQ(folder.exit_status, 2);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path())) << "no mesh written before the refusal";
}

// stderr a file: the log lines only, no carriage return or escape sequence.
TEST(MeshProgress, NoControlCharactersWithoutATerminal) {
  const ScratchDir dir("progress-file");
  const ProcessResult run = run_tetpress({spot, "-o", dir.file("out.msh").string(), "-l", "11"});
  ASSERT_EQ(run.exit_status, 0) << run.err;
  EXPECT_EQ(run.err.find('\r'), std::string::npos);
  EXPECT_EQ(run.err.find('\033'), std::string::npos);
  EXPECT_NE(run.err.find("tetpress: info: grid:"), std::string::npos) << run.err;
}

// On a terminal (script(1) gives the program a pseudo-terminal): one progress line per stage,
// redrawn in place, ended with the stage's time, and every log line on a line of its own.
TEST(MeshProgress, ALineThatUpdatesInPlaceOnATerminal) {
  const ScratchDir dir("progress-tty");
  const std::string command = shell_quote(TETPRESS_BINARY) + " " + shell_quote(spot) + " -o " +
                              shell_quote(dir.file("out.msh").string()) + " -l 13";
  const ProcessResult run = run_process("script", {"-q", "-e", "-c", command, "/dev/null"});
  ASSERT_EQ(run.exit_status, 0) << run.out << run.err;
  const std::string& screen = run.out;
  for (const char* stage : {"grid", "dmesh", "compress", "improve"}) {
    const std::string line = std::string("tetpress: ") + stage;
    EXPECT_NE(screen.find(line), std::string::npos) << stage << "\n" << screen;
    EXPECT_NE(screen.find("100.0%  done in"), std::string::npos);
  }
  EXPECT_NE(screen.find("\r\033[2K"), std::string::npos) << "lines are redrawn in place";
  // A log line starts a line: after a newline or after the erased progress line.
  for (std::size_t at = screen.find("tetpress: info:"); at != std::string::npos;
       at = screen.find("tetpress: info:", at + 1)) {
    ASSERT_GT(at, 0u);
    const bool after_newline = screen[at - 1] == '\n';
    const bool after_erase = at >= 4 && screen.compare(at - 4, 4, "\033[2K") == 0;
    EXPECT_TRUE(after_newline || after_erase) << screen.substr(at > 60 ? at - 60 : 0, 120);
  }
  EXPECT_EQ(screen.find("%tetpress: info"), std::string::npos);
}

}  // namespace
}  // namespace tetpress::testing
