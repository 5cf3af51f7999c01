// String constants are interned by value, looked up without building a std::string,
// and a copied material (a rewrite extends a copy of its input) keeps its ids and
// grows apart from the original.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "algebra/material.h"

using namespace cl;

TEST_CASE("string constants intern by value, in copies as in the original") {
    Material m;
    std::vector<std::string> names;
    for (int i = 0; i < 200; ++i) {
        // Short ones (in std::string's inline buffer) and long ones (on the heap).
        std::string name = std::to_string(i * 7919 % 1000);
        name += i % 3 ? "_long_enough_for_the_heap" : "s";
        names.push_back(name);
    }
    std::vector<uint32_t> ids;
    for (const std::string& s : names) ids.push_back(m.intern_string(std::string_view(s)));
    for (size_t i = 0; i < names.size(); ++i) {
        REQUIRE(m.str(ids[i]) == names[i]);
        REQUIRE(m.intern_string(names[i]) == ids[i]);  // found again, not added
    }
    TermId ggx = m.const_string("ggx");
    REQUIRE(m.const_str(ggx) == "ggx");
    REQUIRE(m.const_string(std::string("g") + "gx") == ggx);
    const size_t terms = m.size();

    Material copy = m;
    // New strings in the copy: the ids continue, the original does not see them.
    uint32_t beckmann = copy.intern_string("beckmann");
    REQUIRE(beckmann == m.intern_string("beckmann"));  // the same next id in both
    REQUIRE(copy.const_string("ggx") == ggx);
    REQUIRE(copy.size() == terms);
    for (int i = 0; i < 100; ++i) copy.intern_string(std::to_string(i) + "extra");
    for (size_t i = 0; i < names.size(); ++i) REQUIRE(copy.intern_string(names[i]) == ids[i]);
    REQUIRE(copy.str(beckmann) == "beckmann");
    REQUIRE(m.str(beckmann) == "beckmann");
    TermId ward = copy.const_string("ward");
    REQUIRE(copy.const_str(ward) == "ward");
    REQUIRE(ward == terms);  // one new term
    REQUIRE(m.size() == terms);
}
