// keyrig serve's library of shows (formats/rig/show_library.hpp): every FOLDER/*.json by name,
// each checked as `keyrig check SHOW --rig RIG` checks it; all or nothing.
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "kr/formats/rig/show_library.hpp"

namespace {

namespace fs = std::filesystem;

const std::string examples = KR_EXAMPLES_DIR;
const std::string rig_file = examples + "/animatronic-head.bench.rig.json";

class ShowLibrary : public testing::Test {
protected:
    void SetUp() override {
        m_dir = fs::temp_directory_path() / ("kr-library-" + std::to_string(getpid()) + "-" +
                                             testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::create_directories(m_dir);
        m_rig = kr::rig::load_rig_file(rig_file);
        ASSERT_TRUE(m_rig.rig.has_value());
    }
    void TearDown() override { fs::remove_all(m_dir); }
    void copy_example(const std::string& as) { fs::copy_file(examples + "/animatronic-head.json", m_dir / as); }
    void write(const std::string& name, const std::string& text) { std::ofstream(m_dir / name) << text; }
    kr::rig::show_library_result load() { return kr::rig::load_show_library(m_dir.string(), m_rig, rig_file); }

    fs::path m_dir;
    kr::rig::rig_load_result m_rig;
};

std::string all(const std::vector<kr::formats::diagnostic>& problems) {
    std::string s;
    for (const auto& d : problems) {
        s += d.to_string() + "\n";
    }
    return s;
}

TEST_F(ShowLibrary, NamesEveryShowOfTheFolderByItsFileName) {
    copy_example("greeting.json");
    copy_example("farewell.json");
    write("notes.txt", "not a show");
    const auto r = load();
    ASSERT_TRUE(r.library.has_value()) << all(r.problems);
    EXPECT_EQ(r.library->names(), (std::vector<std::string>{"farewell", "greeting"}));
    ASSERT_NE(r.library->find("greeting"), nullptr);
    EXPECT_FALSE(r.library->find("greeting")->channels.empty());
    EXPECT_EQ(r.library->find("notes"), nullptr);
}

TEST_F(ShowLibrary, OneBadShowAndThereIsNoLibraryOnlyItsProblemWithFileLineAndColumn) {
    copy_example("greeting.json");
    write(
        "broken.json",
        "{\n  \"keyrig\": 1,\n  \"channels\": [\n    {\"name\": \"jaw\", \"type\": \"scalar\", \"keys\": 7}\n  ]\n}\n");
    const auto r = load();
    EXPECT_FALSE(r.library.has_value());
    ASSERT_FALSE(r.problems.empty());
    const std::string text = all(r.problems);
    EXPECT_NE(text.find("broken.json:4:"), std::string::npos) << text;
    EXPECT_NE(text.find("/channels/0/keys"), std::string::npos) << text;
}

TEST_F(ShowLibrary, AShowThatLacksAChannelOfTheRigIsAProblemNamingTheShow) {
    write(
        "jaw-only.json",
        R"({"keyrig": 1, "channels": [{"name": "jaw", "type": "scalar", "keys": [{"t": 0, "v": 0}, {"t": 1, "v": 1}]}]})");
    const auto r = load();
    EXPECT_FALSE(r.library.has_value());
    const std::string text = all(r.problems);
    EXPECT_NE(text.find("for show jaw-only"), std::string::npos) << text;
    EXPECT_NE(text.find(rig_file), std::string::npos) << "the problem points into the rig: " << text;
}

TEST_F(ShowLibrary, AMissingOrEmptyFolderIsAProblem) {
    EXPECT_NE(all(load().problems).find("no show"), std::string::npos);
    const auto missing = kr::rig::load_show_library((m_dir / "nowhere").string(), m_rig, rig_file);
    EXPECT_FALSE(missing.library.has_value());
    EXPECT_NE(all(missing.problems).find("not a folder"), std::string::npos);
}

} // namespace
