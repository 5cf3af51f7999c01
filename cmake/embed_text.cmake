# Writes the file IN into a C++ source OUT that defines cl::embedded_catalog_json().
file(READ ${IN} _text)
set(_delim "CLJSON")
file(WRITE ${OUT} "// generated from ${IN}; do not edit\n#include <string_view>\nnamespace cl { std::string_view embedded_catalog_json() { return R\"${_delim}(${_text})${_delim}\"; } }\n")
