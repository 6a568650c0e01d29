#pragma once
// The standard streams without their load-time initialiser, for the executable's main.cpp (its
// first include, so that CLI11's headers find <iostream> already read). Until GCC 13, <iostream>
// puts a static std::ios_base::Init in every file that includes it, and the first one builds the
// eight standard streams and the classic locale while the program loads: 0.1 M instructions and
// about ten page faults that `deltasim --version` has no use for (docs/bench/startup.md). Here the
// streams are only declared; main() constructs the std::ios_base::Init after --version, before
// anything uses a stream. With another standard library, or libstdc++ 13 on (which initialises the
// streams in the library itself), this is plain <iostream>.
#include <version>

#if defined(_GLIBCXX_RELEASE) && _GLIBCXX_RELEASE < 13 && !defined(_GLIBCXX_IOSTREAM)
#define _GLIBCXX_IOSTREAM 1
#define DELTASIM_LAZY_IOSTREAM 1
#include <istream>
#include <ostream>
// <iostream>'s declarations, as it writes them.
namespace std _GLIBCXX_VISIBILITY(default) {
_GLIBCXX_BEGIN_NAMESPACE_VERSION
extern istream cin;
extern ostream cout;
extern ostream cerr;
extern ostream clog;
#ifdef _GLIBCXX_USE_WCHAR_T
extern wistream wcin;
extern wostream wcout;
extern wostream wcerr;
extern wostream wclog;
#endif
_GLIBCXX_END_NAMESPACE_VERSION
}  // namespace std
#else
#include <iostream>
#endif
