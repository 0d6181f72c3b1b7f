// The shows a long-running player (keyrig serve) can play: every `FOLDER/*.json`, named by its
// file name without `.json`, each loaded and checked alone and then against the rig — the same
// checks as `keyrig check SHOW --rig RIG`. All or nothing: one bad show and there is no library,
// only every problem (so a reload that finds one keeps the library it had).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "kr/formats/json/diagnostic.hpp"
#include "kr/formats/rig/rig_loader.hpp"
#include "kr/formats/show/show_model.hpp"

namespace kr::rig {

struct show_library {
    std::string folder;
    std::map<std::string, show::show_model> shows; ///< by name

    /// The show named `name`, or null.
    [[nodiscard]] const show::show_model* find(const std::string& name) const;
    [[nodiscard]] std::vector<std::string> names() const;
};

struct show_library_result {
    std::optional<show_library> library;
    std::vector<formats::diagnostic> problems;
};

/// Loads the library of `folder` for `rig` (a rig that loaded: `rig.rig` has a value, its text
/// kept for positions), whose file is `rig_file`. A folder that cannot be read, or that has no
/// show, is a problem too.
[[nodiscard]] show_library_result load_show_library(const std::string& folder, const rig_load_result& rig,
                                                    const std::string& rig_file);

} // namespace kr::rig
