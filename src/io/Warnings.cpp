#include "tessera/io/Warnings.hpp"

#include "tessera/core/Error.hpp"

#include <cstddef>
#include <map>
#include <sstream>

namespace tessera {

namespace {

// The text between the first two double quotes of `line` ("" without them).
std::string firstQuoted(const std::string& line) {
    const std::size_t open = line.find('"');
    const std::size_t close = open == std::string::npos ? open : line.find('"', open + 1);
    return close == std::string::npos ? "" : line.substr(open + 1, close - open - 1);
}

// The text between the first "[ '" and "' ]" of `line`, tinyobjloader's quoting of material names.
std::string bracketQuoted(const std::string& line) {
    const std::size_t open = line.find("[ ");
    const std::size_t close = open == std::string::npos ? open : line.find(" ]", open + 2);
    return close == std::string::npos ? "" : line.substr(open + 2, close - open - 2);
}

}  // namespace

void addTinyobjWarnings(const std::string& file, const std::string& tinyobjText, Warnings& warnings) {
    std::istringstream in(tinyobjText);
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty()) {
            continue;
        }
        // tinyobjloader's lines quote the file's names as they are: made readable like every name.
        Warning warning{readable(line), readable(line), readable(file) + ": " + readable(line)};
        // The kinds tinyobjloader writes once per material; any other line is a kind of its own.
        if (line.rfind("Both `d` and `Tr`", 0) == 0) {
            warning.kind = "materials give both `d` and `Tr` (tinyobjloader uses `d`)";
            warning.example = quotedText(firstQuoted(line));
        } else if (line.rfind("material [", 0) == 0 && line.find("not found in .mtl") != std::string::npos) {
            warning.kind = "materials named by usemtl are not in the MTL file";
            warning.example = readable(bracketQuoted(line));
        }
        warnings.push_back(std::move(warning));
    }
}

std::vector<std::string> warningLines(const Warnings& warnings, bool verbose, std::size_t examples) {
    std::map<std::string, std::vector<const Warning*>> byKind;
    for (const Warning& warning : warnings) {
        byKind[warning.kind].push_back(&warning);
    }
    std::vector<std::string> lines;
    for (const Warning& warning : warnings) {
        const std::vector<const Warning*>& same = byKind[warning.kind];
        if (verbose || same.size() == 1) {
            lines.push_back(warning.text);
            continue;
        }
        if (same.front() != &warning) {
            continue;  // the kind's line stands at its first warning
        }
        std::string line = std::to_string(same.size()) + " " + warning.kind + ", e.g. ";
        for (std::size_t i = 0; i < same.size() && i < examples; ++i) {
            line += (i == 0 ? "" : ", ") + same[i]->example;
        }
        lines.push_back(line + (same.size() > examples ? ", ... (--verbose lists them all)" : " (--verbose lists them in full)"));
    }
    return lines;
}

}  // namespace tessera
