#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io/config.hpp"

using namespace ffibvs;
using namespace ffibvs::io;

namespace {
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Config, TypedGettersAndDefaults) {
  const Config c = Config::parse("a = 1.5\nb = 2\n[s]\nname = \"x\"\nflag = true\nv = [1, 2.5]\n", "t.toml");
  EXPECT_DOUBLE_EQ(c.number("a", 0), 1.5);
  EXPECT_DOUBLE_EQ(c.number("b", 0), 2.0);  // integers read as numbers
  EXPECT_EQ(c.integer("b", 0), 2);
  EXPECT_EQ(c.string("s.name", ""), "x");
  EXPECT_TRUE(c.boolean("s.flag", false));
  EXPECT_EQ(c.numbers("s.v", {}), (std::vector<double>{1, 2.5}));
  EXPECT_DOUBLE_EQ(c.number("missing", 7), 7);
  EXPECT_NO_THROW(c.reject_unknown());
}

TEST(Config, WrongTypeNamesFileLineAndKey) {
  const Config c = Config::parse("[ibvs]\n\nk = \"fast\"\n", "x.toml");
  const std::string m = message_of([&] { (void)c.number("ibvs.k", 0); });
  EXPECT_NE(m.find("x.toml:3"), std::string::npos) << m;
  EXPECT_NE(m.find("ibvs.k"), std::string::npos) << m;
  EXPECT_NE(m.find("expected a number"), std::string::npos) << m;
  EXPECT_NE(message_of([&] { (void)c.integer("ibvs.k", 0); }), "");
}

TEST(Config, UnknownKeysAreReportedWithTheirLines) {
  const Config c = Config::parse("a = 1\n[t]\nknown = 2\ntypo = 3\n[[arr]]\nx = 1\n[[arr]]\ny = 2\n", "u.toml");
  (void)c.number("a", 0);
  (void)c.number("t.known", 0);
  (void)c.array_size("arr");
  (void)c.number("arr[0].x", 0);
  const std::string m = message_of([&] { c.reject_unknown(); });
  EXPECT_NE(m.find("u.toml:4: unknown key t.typo"), std::string::npos) << m;
  EXPECT_NE(m.find("u.toml:8: unknown key arr[1].y"), std::string::npos) << m;
  EXPECT_EQ(m.find("t.known"), std::string::npos) << m;
  c.touch("t");
  (void)c.number("arr[1].y", 0);
  EXPECT_NO_THROW(c.reject_unknown());
}

TEST(Config, SyntaxErrorAndMissingFile) {
  EXPECT_NE(message_of([] { (void)Config::parse("a = \n", "bad.toml"); }).find("bad.toml:1"), std::string::npos);
  EXPECT_NE(message_of([] { (void)Config::load("/nonexistent/c.toml"); }).find("/nonexistent/c.toml"),
            std::string::npos);
}

TEST(Config, ValidatedTurnsInvalidParameterIntoALocatedError) {
  const Config c = Config::parse("[camera]\nhfov_rad = 4.0\n", "cam.toml");
  const double h = c.number("camera.hfov_rad", 1);
  const std::string m = message_of([&] {
    c.validated([&] { check::open("camera", "hfov_rad", h, 0, 3.14159); });
  });
  EXPECT_EQ(m, "cam.toml:2: camera.hfov_rad = 4: allowed (0, 3.14159)");
}

TEST(Config, ChoiceListsAllowedNames) {
  enum class R { A, B };
  const Config c = Config::parse("rule = \"c\"\n", "e.toml");
  const std::string m = message_of([&] { (void)c.choice("rule", R::A, {{"a", R::A}, {"b", R::B}}); });
  EXPECT_NE(m.find("allowed one of a, b"), std::string::npos) << m;
}

namespace {
std::filesystem::path write(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
  return p;
}
}  // namespace

TEST(Config, BaseFilesMergeTablesAndReplaceValuesAndNameTheFileOfEachKey) {
  const auto dir = std::filesystem::temp_directory_path() / "ffibvs_config_base_test";
  std::filesystem::remove_all(dir);
  write(dir / "root.toml", "a = 1\nv = [1, 2, 3]\n[t]\nx = 1\ny = 2\n\ntypo = 9\n");
  write(dir / "mid" / "mid.toml", "base = \"../root.toml\"\n[t]\ny = 20\nz = 30\n");
  const auto leaf = write(dir / "leaf.toml", "base = \"mid/mid.toml\"\nv = [7]\n[t]\nz = 300\nname = \"leaf\"\n");
  const Config c = Config::load(leaf);
  EXPECT_EQ(c.number("a", 0), 1);                             // from root
  EXPECT_EQ(c.numbers("v", {}), std::vector<double>{7});      // an array replaces, not appends
  EXPECT_EQ(c.number("t.x", 0), 1);                           // tables merge key by key
  EXPECT_EQ(c.number("t.y", 0), 20);
  EXPECT_EQ(c.number("t.z", 0), 300);
  EXPECT_EQ(c.string("t.name", ""), "leaf");
  EXPECT_FALSE(c.has("base"));
  // Messages name the file a key came from.
  EXPECT_NE(c.where("t.y").find("mid.toml:3"), std::string::npos) << c.where("t.y");
  EXPECT_NE(c.where("t.z").find("leaf.toml:4"), std::string::npos) << c.where("t.z");
  const std::string m = message_of([&] { c.reject_unknown(); });
  EXPECT_NE(m.find("root.toml:7: unknown key t.typo"), std::string::npos) << m;
  // text() is the merged document, self-contained: parsing it gives the same values.
  const Config again = Config::parse(c.text(), "merged");
  EXPECT_EQ(again.number("t.y", 0), 20);
  EXPECT_EQ(again.numbers("v", {}), std::vector<double>{7});
  EXPECT_FALSE(again.has("base"));
  // Without a base, text() is the file's own text.
  EXPECT_EQ(Config::load(dir / "root.toml").text(), "a = 1\nv = [1, 2, 3]\n[t]\nx = 1\ny = 2\n\ntypo = 9\n");
}

TEST(Config, ABaseListLaysEachOverTheOneBeforeAndOverlaysGoOnTop) {
  const auto dir = std::filesystem::temp_directory_path() / "ffibvs_config_base_list_test";
  std::filesystem::remove_all(dir);
  write(dir / "world.toml", "[w]\nx = 1\ny = 2\n[s]\nk = 1\n");
  write(dir / "stack.toml", "[s]\nk = 2\nm = 3\n");
  const auto both = write(dir / "both.toml", "base = [\"world.toml\", \"stack.toml\"]\n[w]\ny = 20\n");
  const Config c = Config::load(both);
  EXPECT_EQ(c.number("w.x", 0), 1);   // from the first base
  EXPECT_EQ(c.number("s.k", 0), 2);   // the second base over the first
  EXPECT_EQ(c.number("s.m", 0), 3);
  EXPECT_EQ(c.number("w.y", 0), 20);  // the file over both
  EXPECT_NE(c.where("s.k").find("stack.toml:2"), std::string::npos) << c.where("s.k");
  // Overlays go over the merged file, in order (ffibvs faults --stack).
  const auto o1 = write(dir / "o1.toml", "[w]\ny = 200\n[s]\nm = 30\n");
  const auto o2 = write(dir / "o2.toml", "[s]\nm = 300\n");
  const Config over = Config::load(dir / "world.toml", {o1, o2});
  EXPECT_EQ(over.number("w.x", 0), 1);
  EXPECT_EQ(over.number("w.y", 0), 200);
  EXPECT_EQ(over.number("s.m", 0), 300);
  EXPECT_NE(over.where("s.m").find("o2.toml"), std::string::npos);
  EXPECT_EQ(Config::parse(over.text(), "merged").number("s.m", 0), 300);  // text() is the merged document
  // A bad list names the file and line.
  const auto bad = write(dir / "bad.toml", "base = [\"world.toml\", 3]\n");
  EXPECT_NE(message_of([&] { (void)Config::load(bad); }).find("bad.toml:1: base = must be the path"), std::string::npos)
      << message_of([&] { (void)Config::load(bad); });
  const auto empty = write(dir / "empty.toml", "base = []\n");
  EXPECT_NE(message_of([&] { (void)Config::load(empty); }).find("empty.toml:1: base = must be"), std::string::npos);
  const auto missing = write(dir / "missing.toml", "base = [\"world.toml\", \"nowhere.toml\"]\n");
  EXPECT_NE(message_of([&] { (void)Config::load(missing); }).find("nowhere.toml"), std::string::npos);
  EXPECT_NE(message_of([&] { (void)Config::load(dir / "world.toml", {dir / "no_overlay.toml"}); }).find("no_overlay.toml"),
            std::string::npos);
}

TEST(Config, BaseErrorsNameTheFile) {
  const auto dir = std::filesystem::temp_directory_path() / "ffibvs_config_base_errors";
  std::filesystem::remove_all(dir);
  const auto missing = write(dir / "missing.toml", "base = \"nowhere.toml\"\n");
  EXPECT_NE(message_of([&] { (void)Config::load(missing); }).find("missing.toml: base = \"" + (dir / "nowhere.toml").string()),
            std::string::npos)
      << message_of([&] { (void)Config::load(missing); });
  write(dir / "a.toml", "base = \"b.toml\"\n");
  write(dir / "b.toml", "base = \"a.toml\"\n");
  EXPECT_NE(message_of([&] { (void)Config::load(dir / "a.toml"); }).find("a cycle of base files"), std::string::npos);
  const auto wrong = write(dir / "wrong.toml", "x = 1\nbase = 3\n");
  EXPECT_NE(message_of([&] { (void)Config::load(wrong); }).find("wrong.toml:2: base = must be the path"),
            std::string::npos)
      << message_of([&] { (void)Config::load(wrong); });
  const auto bad_syntax = write(dir / "bad_base.toml", "a = \n");
  const auto child = write(dir / "child.toml", "base = \"bad_base.toml\"\n");
  EXPECT_NE(message_of([&] { (void)Config::load(child); }).find("bad_base.toml:1: TOML syntax error"),
            std::string::npos);
  (void)bad_syntax;
}
