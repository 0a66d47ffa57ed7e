#include "speech/viseme_map.h"

#include <array>
#include <string>

namespace speech {

namespace {

using K = PhonemeClass;

struct Entry {
  std::string_view symbol;
  int viseme;
  K kind;
};

// espeak-ng mnemonics and SAMPA, matched whole first (after dropping length and stress marks).
constexpr Entry kNames[] = {
    {"p", 1, K::Bilabial},       {"b", 1, K::Bilabial},       {"m", 1, K::Bilabial},
    {"B", 1, K::Consonant},  // β: lips near, not closed
    {"f", 2, K::Labiodental},    {"v", 2, K::Labiodental},    {"F", 2, K::Labiodental},
    {"pf", 2, K::Labiodental},   {"T", 3, K::Consonant},      {"D", 3, K::Consonant},
    {"t", 4, K::Consonant},      {"d", 4, K::Consonant},      {"t#", 4, K::Consonant},
    {"d#", 4, K::Consonant},     {"t2", 4, K::Consonant},     {"d2", 4, K::Consonant},
    {"k", 5, K::Consonant},      {"g", 5, K::Consonant},      {"x", 5, K::Consonant},
    {"G", 5, K::Consonant},      {"N", 5, K::Consonant},      {"c", 5, K::Consonant},
    {"q", 5, K::Consonant},      {"h", 5, K::Consonant},      {"?", 5, K::Consonant},
    {"S", 6, K::Consonant},      {"Z", 6, K::Consonant},      {"tS", 6, K::Consonant},
    {"dZ", 6, K::Consonant},     {"C", 6, K::Consonant},      {"s", 7, K::Consonant},
    {"z", 7, K::Consonant},      {"ts", 7, K::Consonant},     {"dz", 7, K::Consonant},
    {"n", 8, K::Consonant},      {"l", 8, K::Consonant},      {"n^", 8, K::Consonant},
    {"J", 8, K::Consonant},      {"l^", 8, K::Consonant},     {"L", 8, K::Consonant},
    {"l/", 8, K::Consonant},     {"r", 9, K::Consonant},      {"R", 9, K::Consonant},
    {"*", 9, K::Consonant},      {"r-", 9, K::Consonant},     {"R2", 9, K::Consonant},
    {"rr", 9, K::Consonant},     {"a", 10, K::Vowel},         {"A", 10, K::Vowel},
    {"a#", 10, K::Vowel},        {"&", 10, K::Vowel},         {"V", 10, K::Vowel},
    {"6", 10, K::Vowel},         {"A~", 10, K::Vowel},        {"a~", 10, K::Vowel},
    {"aI", 10, K::Vowel},        {"aU", 10, K::Vowel},        {"e", 11, K::Vowel},
    {"E", 11, K::Vowel},         {"@", 11, K::Vowel},         {"3", 11, K::Vowel},
    {"E~", 11, K::Vowel},        {"e~", 11, K::Vowel},        {"eI", 11, K::Vowel},
    {"e@", 11, K::Vowel},        {"@U", 11, K::Vowel},        {"@2", 11, K::Vowel},
    {"i", 12, K::Vowel},         {"I", 12, K::Vowel},         {"I#", 12, K::Vowel},
    {"I2", 12, K::Vowel},        {"i@", 12, K::Vowel},        {"j", 12, K::Consonant},
    {"o", 13, K::RoundedVowel},  {"O", 13, K::RoundedVowel},  {"Q", 13, K::RoundedVowel},
    {"0", 13, K::RoundedVowel},  {"O~", 13, K::RoundedVowel}, {"o~", 13, K::RoundedVowel},
    {"oU", 13, K::RoundedVowel}, {"OI", 13, K::RoundedVowel}, {"9", 13, K::RoundedVowel},
    {"W~", 13, K::RoundedVowel}, {"9~", 13, K::RoundedVowel}, {"u", 14, K::RoundedVowel},
    {"U", 14, K::RoundedVowel},  {"w", 14, K::RoundedVowel},  {"y", 14, K::RoundedVowel},
    {"Y", 14, K::RoundedVowel},  {"2", 14, K::RoundedVowel},  {"W", 14, K::RoundedVowel},
    {"U@", 14, K::RoundedVowel}, {"H", 14, K::RoundedVowel},
};

// IPA by first code point.
struct IpaEntry {
  char32_t cp;
  int viseme;
  K kind;
};
constexpr IpaEntry kIpa[] = {
    {U'p', 1, K::Bilabial},      {U'b', 1, K::Bilabial},      {U'm', 1, K::Bilabial},
    {U'β', 1, K::Consonant},     {U'ɸ', 1, K::Consonant},     {U'f', 2, K::Labiodental},
    {U'v', 2, K::Labiodental},   {U'ɱ', 2, K::Labiodental},   {U'ʋ', 2, K::Labiodental},
    {U'θ', 3, K::Consonant},     {U'ð', 3, K::Consonant},     {U't', 4, K::Consonant},
    {U'd', 4, K::Consonant},     {U'ʈ', 4, K::Consonant},     {U'ɖ', 4, K::Consonant},
    {U'k', 5, K::Consonant},     {U'g', 5, K::Consonant},     {U'ɡ', 5, K::Consonant},
    {U'ŋ', 5, K::Consonant},     {U'x', 5, K::Consonant},     {U'ɣ', 5, K::Consonant},
    {U'c', 5, K::Consonant},     {U'ɟ', 5, K::Consonant},     {U'q', 5, K::Consonant},
    {U'χ', 5, K::Consonant},     {U'h', 5, K::Consonant},     {U'ʔ', 5, K::Consonant},
    {U'ɦ', 5, K::Consonant},     {U'ʃ', 6, K::Consonant},     {U'ʒ', 6, K::Consonant},
    {U'ç', 6, K::Consonant},     {U'ʂ', 6, K::Consonant},     {U'ʐ', 6, K::Consonant},
    {U'ɕ', 6, K::Consonant},     {U'ʑ', 6, K::Consonant},     {U's', 7, K::Consonant},
    {U'z', 7, K::Consonant},     {U'n', 8, K::Consonant},     {U'l', 8, K::Consonant},
    {U'ɲ', 8, K::Consonant},     {U'ʎ', 8, K::Consonant},     {U'ɫ', 8, K::Consonant},
    {U'ɳ', 8, K::Consonant},     {U'ɭ', 8, K::Consonant},     {U'r', 9, K::Consonant},
    {U'ɾ', 9, K::Consonant},     {U'ʁ', 9, K::Consonant},     {U'ɹ', 9, K::Consonant},
    {U'ʀ', 9, K::Consonant},     {U'ɻ', 9, K::Consonant},     {U'a', 10, K::Vowel},
    {U'ɑ', 10, K::Vowel},        {U'æ', 10, K::Vowel},        {U'ʌ', 10, K::Vowel},
    {U'ɐ', 10, K::Vowel},        {U'e', 11, K::Vowel},        {U'ɛ', 11, K::Vowel},
    {U'ə', 11, K::Vowel},        {U'ɜ', 11, K::Vowel},        {U'ɚ', 11, K::Vowel},
    {U'i', 12, K::Vowel},        {U'ɪ', 12, K::Vowel},        {U'j', 12, K::Consonant},
    {U'ɨ', 12, K::Vowel},        {U'o', 13, K::RoundedVowel}, {U'ɔ', 13, K::RoundedVowel},
    {U'ɒ', 13, K::RoundedVowel}, {U'œ', 13, K::RoundedVowel}, {U'u', 14, K::RoundedVowel},
    {U'ʊ', 14, K::RoundedVowel}, {U'w', 14, K::RoundedVowel}, {U'y', 14, K::RoundedVowel},
    {U'ʏ', 14, K::RoundedVowel}, {U'ø', 14, K::RoundedVowel}, {U'ɯ', 14, K::RoundedVowel},
    {U'ɥ', 14, K::RoundedVowel},
};

// Length, stress, syllable and tie marks that do not change the mouth shape.
bool isMark(char c) {
  return c == ':' || c == '\'' || c == ',' || c == ';' || c == '`' || c == '%' || c == '=' ||
         c == '!';
}

// The first UTF-8 code point (0 on malformed input).
char32_t firstCodePoint(std::string_view s) {
  if (s.empty()) return 0;
  const auto c = static_cast<unsigned char>(s[0]);
  int n = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
  if (n == 0 || static_cast<int>(s.size()) < n) return 0;
  char32_t cp = n == 1 ? c : n == 2 ? (c & 0x1f) : n == 3 ? (c & 0x0f) : (c & 0x07);
  for (int i = 1; i < n; ++i) {
    const auto b = static_cast<unsigned char>(s[static_cast<size_t>(i)]);
    if ((b >> 6) != 2) return 0;
    cp = (cp << 6) | (b & 0x3f);
  }
  return cp;
}

}  // namespace

bool isSilence(std::string_view s) {
  return s.empty() || s[0] == '_' || s[0] == '|';
}

bool isModifier(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!isMark(c)) return false;
  return true;
}

std::optional<VisemeClass> visemeForPhoneme(std::string_view symbol) {
  if (isSilence(symbol)) return VisemeClass{0, K::Silence};
  // Drop leading stress marks and trailing length/stress/palatalisation marks.
  while (!symbol.empty() && isMark(symbol.front())) symbol.remove_prefix(1);
  while (!symbol.empty() && isMark(symbol.back())) symbol.remove_suffix(1);
  if (symbol.empty()) return std::nullopt;
  for (const Entry& e : kNames)
    if (e.symbol == symbol) return VisemeClass{e.viseme, e.kind};
  // IPA affricates (tʃ, dʒ) before the prefix rule would read them as t, d.
  if (symbol.find("ʃ") != std::string_view::npos || symbol.find("ʒ") != std::string_view::npos)
    return VisemeClass{6, K::Consonant};
  // Longer espeak names (`tS;`, `aI@`, `i@3`): the longest known prefix.
  for (size_t len = symbol.size() - 1; len >= 1; --len) {
    for (const Entry& e : kNames)
      if (e.symbol == symbol.substr(0, len)) return VisemeClass{e.viseme, e.kind};
    if (len == 1) break;
  }
  const char32_t cp = firstCodePoint(symbol);
  for (const IpaEntry& e : kIpa)
    if (e.cp == cp) return VisemeClass{e.viseme, e.kind};
  return std::nullopt;
}

}  // namespace speech
