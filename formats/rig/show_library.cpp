#include "kr/formats/rig/show_library.hpp"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "kr/formats/show/show_loader.hpp"

namespace kr::rig {

const show::show_model* show_library::find(const std::string& name) const {
    const auto it = shows.find(name);
    return it == shows.end() ? nullptr : &it->second;
}

std::vector<std::string> show_library::names() const {
    std::vector<std::string> out;
    for (const auto& [name, show] : shows) {
        out.push_back(name);
    }
    return out;
}

namespace {

formats::diagnostic about_folder(const std::string& folder, std::string message) {
    formats::diagnostic d;
    d.file = folder;
    d.message = std::move(message);
    d.has_position = false;
    return d;
}

} // namespace

show_library_result load_show_library(const std::string& folder, const rig_load_result& rig,
                                      const std::string& rig_file) {
    namespace fs = std::filesystem;
    show_library_result result;
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) {
        result.problems.push_back(about_folder(folder, "not a folder of shows (--shows DIR)"));
        return result;
    }
    std::vector<fs::path> files;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        if (it->path().extension() == ".json" && it->is_regular_file(ec)) {
            files.push_back(it->path());
        }
    }
    if (ec) {
        result.problems.push_back(about_folder(folder, "cannot be read: " + ec.message()));
        return result;
    }
    if (files.empty()) {
        result.problems.push_back(about_folder(folder, "has no show (no *.json file)"));
        return result;
    }
    std::sort(files.begin(), files.end());
    show_library library;
    library.folder = folder;
    for (const fs::path& file : files) {
        show::show_load_result loaded = show::load_show_file(file.string());
        result.problems.insert(result.problems.end(), loaded.problems.begin(), loaded.problems.end());
        if (!loaded.show || !rig.rig) {
            continue;
        }
        const std::string name = file.stem().string();
        for (formats::diagnostic d : check_rig_against_show(*rig.rig, *loaded.show, rig.text, rig_file)) {
            d.message = "for show " + name + " (" + file.string() + "): " + d.message;
            result.problems.push_back(std::move(d));
        }
        library.shows.emplace(name, std::move(*loaded.show));
    }
    if (result.problems.empty()) {
        result.library = std::move(library);
    }
    return result;
}

} // namespace kr::rig
