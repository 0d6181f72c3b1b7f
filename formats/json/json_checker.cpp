#include "kr/formats/json/json_checker.hpp"

#include <filesystem>
#include <fstream>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace kr::formats {

using nlohmann::json;

std::string diagnostic::to_string() const {
    if (!has_position) {
        return file + ": " + message;
    }
    return file + ":" + std::to_string(where.line) + ":" + std::to_string(where.column) + ": " +
           (pointer.empty() ? "/" : pointer) + ": " + message;
}

void resolve_positions(const json_positions& positions, std::vector<diagnostic>& diagnostics) {
    std::vector<json_positions::request> requests;
    requests.reserve(diagnostics.size());
    for (diagnostic& d : diagnostics) {
        requests.push_back({d.pointer, false, &d.where});
    }
    positions.resolve(requests);
}

std::optional<json> parse_json_document(std::string_view text, const std::string& file_name,
                                        const json_positions& positions, std::vector<diagnostic>& problems) {
    if (const auto& deep = positions.too_deep()) {
        problems.push_back({file_name, deep->where, deep->pointer,
                            "nested more than " + std::to_string(json_positions::max_nesting) +
                                " levels deep (objects and arrays); a show or rig needs only a few"});
        return std::nullopt;
    }
    try {
        return json::parse(text.begin(), text.end(), nullptr, true, false);
    } catch (const json::parse_error& e) {
        // nlohmann's message is "[json.exception.parse_error.101] parse error at line L, column C: …".
        std::string message = e.what();
        const auto colon = message.find(": ", message.find("column"));
        message = colon == std::string::npos ? message : message.substr(colon + 2);
        const std::size_t offset = e.byte > 0 ? e.byte - 1 : 0;
        problems.push_back({file_name, positions.at_offset(offset), "", "invalid JSON: " + message});
    } catch (const json::exception& e) {
        const std::size_t before = problems.size();
        for (const auto& f : positions.overflowing_numbers()) {
            problems.push_back({file_name, f.where, f.pointer, "number too large for a double"});
        }
        if (problems.size() == before) {
            problems.push_back({file_name, {1, 1}, "", std::string("invalid JSON: ") + e.what()});
        }
    }
    return std::nullopt;
}

void release_freed_memory() noexcept {
#if defined(__GLIBC__)
    malloc_trim(0);
#endif
}

std::optional<std::string> read_document_file(const std::string& path, std::size_t max_bytes, const char* what,
                                              std::vector<diagnostic>& problems) {
    auto fail = [&](const std::string& message) {
        diagnostic d;
        d.file = path;
        d.message = message;
        d.has_position = false;
        problems.push_back(d);
        return std::nullopt;
    };
    const std::string the = std::string("the ") + what;
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec && ec != std::errc::no_such_file_or_directory) {
        // ELOOP (a symlink loop), EACCES on a folder on the way, ENAMETOOLONG…: say which.
        return fail("cannot read " + the + ": " + ec.message());
    }
    if (!std::filesystem::exists(status)) {
        std::error_code link_ec;
        if (std::filesystem::is_symlink(std::filesystem::symlink_status(path, link_ec))) {
            return fail("cannot read " + the + ": it is a symbolic link to nothing (" +
                        std::filesystem::read_symlink(path, link_ec).string() + " does not exist)");
        }
        return fail("cannot read " + the + ": no such file");
    }
    if (std::filesystem::is_directory(status)) {
        return fail("cannot read " + the + ": it is a directory, not a file");
    }
    if (!std::filesystem::is_regular_file(status)) {
        // A FIFO, a device (/dev/zero), a socket: no size to check, maybe no end.
        const char* kind = std::filesystem::is_fifo(status)             ? "a named pipe (FIFO)"
                           : std::filesystem::is_character_file(status) ? "a character device"
                           : std::filesystem::is_block_file(status)     ? "a block device"
                           : std::filesystem::is_socket(status)         ? "a socket"
                                                                        : "not a regular file";
        return fail("cannot read " + the + ": it is " + std::string(kind) + ", not a regular file");
    }
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) {
        return fail("cannot read " + the + ": " + ec.message());
    }
    if (size > max_bytes) {
        return fail(the + " is " + std::to_string(size) + " bytes; the limit is " + std::to_string(max_bytes) +
                    " bytes (" + std::to_string(max_bytes / (1024 * 1024)) + " MiB)");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        return fail("cannot open " + the + " for reading");
    }
    std::ostringstream content;
    content << in.rdbuf();
    return content.str();
}

} // namespace kr::formats
