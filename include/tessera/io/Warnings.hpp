#pragma once

#include <string>
#include <vector>

namespace tessera {

// One warning for the user: something in an input file that tessera reads in a way of its own (a
// texture found only when letter case is ignored, a map that cannot be used, a skipped face) and
// says so. Warnings of one kind collapse into one line when there are several (warningLines).
struct Warning {
    std::string kind;     // what a collapsed line counts, plural: "faces of fewer than three corners were skipped"
    std::string example;  // how a collapsed line names this one: "'Brick.png'", "m.obj line 12"
    std::string text;     // the whole warning: file, place, what is wrong, what tessera does instead
};

// The warnings of one load, in the order they arose.
using Warnings = std::vector<Warning>;

// tinyobjloader's warnings (its `warn` text, one per line) as Warnings of `file`, each kind of its
// own ("Both `d` and `Tr`" once per material, for one) collapsible like tessera's.
void addTinyobjWarnings(const std::string& file, const std::string& tinyobjText, Warnings& warnings);

// The lines to show: every warning of a kind that occurs once, in full; a kind that occurs more
// often as one line "N <kind>, e.g. <first examples>", at the place of its first warning. With
// `verbose`, every warning in full.
std::vector<std::string> warningLines(const Warnings& warnings, bool verbose, std::size_t examples = 3);

}  // namespace tessera
