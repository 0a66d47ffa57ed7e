#pragma once
// Phoneme symbol → MPEG-4 viseme (FAP 1's table, reference mpeg4-fa.md §2.1) and articulation
// class. One table covers espeak-ng's phoneme mnemonics (its Kirshenbaum-like names, for every
// language: `S`, `tS`, `O~`, `R2`, `l^`, …), SAMPA as MBROLA writes it, and IPA as the fallback
// (espeak-ng's IPA mode, or any IPA source): the first code point decides where no name matches.
//
//   viseme  phonemes (espeak / SAMPA)                     IPA
//   1 pbm   p b m (also aspirated, palatalised: p' b;)    p b m
//   2 fv    f v F(ɱ) pf                                   f v ɱ
//   3 th    T D                                           θ ð
//   4 td    t d t# d# t2 d2                               t d ʈ ɖ
//   5 kg    k g x G N(ŋ) c q h ?                          k g ɡ ŋ x ɣ c ɟ q χ h ʔ
//   6 sh    S Z tS dZ C(ç) tS; S;                         ʃ ʒ ç ʂ ʐ ɕ ʑ
//   7 sz    s z ts dz                                     s z
//   8 nl    n l n^ J(ɲ) l^ L(ʎ) l/                        n l ɲ ʎ ɫ ɳ ɭ
//   9 r     r R * r- R2 rr                                r ɾ ʁ ɹ ʀ ɻ
//   10 A:   a A a: A: a# & V 6 A~ aI aU                   a ɑ æ ʌ ɐ
//   11 e    e E e: E: @ 3: E~ eI @U                        e ɛ ə ɜ
//   12 I    i I i: I# j                                   i ɪ j ɨ
//   13 Q    o O Q 0 o: O: O~ oU OI 9 W~ (open rounded)      o ɔ ɒ œ
//   14 U    u U u: w y Y 2 W (close rounded)               u ʊ w y ʏ ø ɯ
// Silence: `_`, `_:`, `_|`, `_!`, `||`, `|`, and the empty symbol.
// Symbols made only of modifiers (`;`, `'`, `,`, `:`) carry no articulation of their own:
// isModifier() says so, and readers fold them into the phoneme before.
#include <optional>
#include <string_view>

#include "speech/phonemes.h"

namespace speech {

struct VisemeClass {
  int viseme = 0;
  PhonemeClass kind = PhonemeClass::Silence;
};

// nullopt for a symbol no table knows.
std::optional<VisemeClass> visemeForPhoneme(std::string_view symbol);
bool isSilence(std::string_view symbol);
bool isModifier(std::string_view symbol);

}  // namespace speech
