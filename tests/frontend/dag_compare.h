#pragma once
// Structural equality of terms across two Materials (two arenas): the same DAG up to
// arena ids. Terms are put into classes bottom-up; a class is (op, type, payload, kid
// classes), where strings compare by content, params by name, closures by name, and the
// children of a Sum as a multiset (its canonical order follows arena ids).
#include <algorithm>
#include <cstring>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "algebra/material.h"

namespace cl::test {

class DagClasses {
public:
    // Class ids for every term of m (index = term id).
    std::vector<int> classify(const Material& m) {
        std::vector<int> cls(m.size(), -1);
        for (TermId id = 0; id < m.size(); ++id) {
            const Term& t = m.term(id);
            std::string payload;
            switch (t.op) {
                case Op::Const:
                    if (t.type == Type::String) {
                        payload = "s:" + m.const_str(id);
                    } else {
                        char buf[sizeof(t.f) + sizeof(t.ival)];
                        std::memcpy(buf, t.f, sizeof(t.f));
                        std::memcpy(buf + sizeof(t.f), &t.ival, sizeof(t.ival));
                        payload.assign(buf, sizeof(buf));
                    }
                    break;
                case Op::Param:
                    payload = static_cast<size_t>(t.ival) < m.params.size()
                                  ? m.params[static_cast<size_t>(t.ival)].name
                                  : "?";
                    break;
                case Op::Closure: payload = m.closure_decl(static_cast<uint32_t>(t.ival)).name; break;
                default: payload = std::to_string(t.ival);
            }
            std::vector<int> kids;
            for (TermId k : m.kids(id)) kids.push_back(cls[k]);
            if (t.op == Op::Sum) std::sort(kids.begin(), kids.end());
            auto key = std::make_tuple(static_cast<int>(t.op), static_cast<int>(t.type), payload, kids);
            auto [it, fresh] = index_.emplace(std::move(key), static_cast<int>(index_.size()));
            (void)fresh;
            cls[id] = it->second;
        }
        return cls;
    }

private:
    std::map<std::tuple<int, int, std::string, std::vector<int>>, int> index_;
};

}  // namespace cl::test
