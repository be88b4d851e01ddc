// IMPASTO_API marks what libimpasto.so exports (installed as <impasto/export.hpp>). The library is
// compiled with hidden visibility, so everything else in it — Impasto's internals and what it
// instantiates from OpenCV, glm and the standard library — stays private to it.
#pragma once

#if defined(__GNUC__) || defined(__clang__)
#define IMPASTO_API __attribute__((visibility("default")))
#else
#define IMPASTO_API
#endif
