#include "marq/net/batch.h"

#include <optional>

namespace marq::net {

BatchResult executeBatch(StateDocument& doc, std::span<const Operation> ops,
                         const OperationRunner& run,
                         const std::function<bool(const Operation&)>& mayModify) {
    const auto modifies = [&](const Operation& op) {
        return mayModify ? mayModify(op) : isModifying(op.kind);
    };
    // A failing operation leaves the document unchanged, so only changes made
    // by earlier operations need undoing: copy only if one of those may modify.
    bool needCopy = false;
    // Scripts are the exception: they stop half-way on a hard error.
    for (std::size_t i = 0; i < ops.size(); ++i) {
        const bool last = i + 1 == ops.size();
        needCopy = needCopy || (modifies(ops[i]) && (!last || ops[i].kind == OpKind::InvokeScript));
    }
    std::optional<StateDocument> before;
    if (needCopy) before.emplace(doc);

    BatchResult batch;
    batch.results.reserve(ops.size());
    for (std::size_t i = 0; i < ops.size(); ++i) {
        batch.results.push_back(run ? run(doc, ops[i]) : doc.apply(ops[i]));
        if (!batch.results.back().ok()) {
            batch.status = batch.results.back().status;
            batch.failedIndex = i;
            if (before) doc = std::move(*before);
            return batch;
        }
    }
    batch.failedIndex = ops.size();
    return batch;
}

}  // namespace marq::net
