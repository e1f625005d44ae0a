#pragma once

// Text to words, one rule for everything that reads a sentence (the synthesis
// front end's word check and the forced aligner's grammar): lower-case words of
// letters, digits, inner apostrophes and any non-ASCII byte (left to espeak-ng);
// everything else, hyphens included, separates words, as the CMU dictionary
// spells the parts of a hyphenated word. Typographic apostrophes (U+2019 and its
// kin) are apostrophes, and typographic dashes, quotes and spaces separate
// words, as their ASCII forms do.

#include <string>
#include <vector>

namespace th {

std::vector<std::string> textWords(const std::string &text);

} // namespace th
