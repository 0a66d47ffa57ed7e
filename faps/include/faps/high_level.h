#pragma once
// FAP 1 (viseme) and FAP 2 (expression) rendered through low-level FAPs.
//
// The standard's decoders may blend viseme/expression targets; talkinghead's faces carry no
// morph targets, so each viseme and expression is a documented table of low-level FAP values
// (FAPU counts, at full intensity) below. A frame's final low-level values are
//     v_k = low_k + blend/63 · Viseme1_k + (1 − blend/63) · Viseme2_k
//               + i1/63 · Expr1_k + i2/63 · Expr2_k
// i.e. the high-level FAPs are *added to* the low-level FAPs of the same frame (rather than
// replacing them, as Xface does), so a stream can refine a viseme with low-level detail.
// The viseme mix follows the standard (blend = 0 gives pure viseme 2), not Xface's
// w = 0.5·(1 − blend/63) (reference mpeg4-fa.md §2.1).
// A frame whose viseme_def (expression_def) is 1 says that its low-level FAPs *define* the
// viseme (expression) — the standard's reading of the flag — so the table is not added again:
// such a frame (what `say` writes) plays by its low-level FAPs, and players that read only
// FAP 1/2 still get the viseme and the expression.
#include <array>

#include "faps/fap_stream.h"

namespace faps {

constexpr int kVisemeCount = 15;     // 0 (none) .. 14
constexpr int kExpressionCount = 7;  // 0 (none) .. 6

// Table row for viseme v (0..14) / expression e (0..6): FAP n at [n-1], FAPU counts.
const std::array<double, kFapCount>& visemeTable(int viseme);
const std::array<double, kFapCount>& expressionTable(int expression);
const char* visemeName(int viseme);          // "p,b,m" ...
const char* expressionName(int expression);  // "joy" ...

// Low-level values (FAPs 3..68) of a resolved frame with FAP 1/2 added as above.
// Entries 0 and 1 (FAP 1/2) of the result are 0.
std::array<double, kFapCount> lowLevelValues(const ResolvedFrame& frame);

}  // namespace faps
