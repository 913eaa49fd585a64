// Words: an enum whose values a text format spells as words ("hex", "rough"). An enum E takes
// part with one overload `words(E)`, found by argument-dependent lookup, that lists its values
// with their words in order; name() and from_name() below, and the schema engine's choices,
// read that list, so each word is spelled once. Nothing here knows a particular enum.
#pragma once

#include <concepts>
#include <optional>
#include <string_view>
#include <type_traits>

namespace mdem {

template <class E> struct Word {
    E value;
    std::string_view name;
};

// An enum with a words() list.
template <class E>
concept Worded = std::is_enum_v<E> && requires(E e) {
    { words(e)[0] } -> std::convertible_to<const Word<E> &>;
};

// The word of `e` ("" if the list misses it).
template <Worded E> constexpr std::string_view name(E e) {
    for (const Word<E> &w : words(e)) {
        if (w.value == e) {
            return w.name;
        }
    }
    return {};
}

// The value spelled `word`, or nothing when no value is.
template <Worded E> constexpr std::optional<E> from_name(std::string_view word) {
    for (const Word<E> &w : words(E{})) {
        if (w.name == word) {
            return w.value;
        }
    }
    return std::nullopt;
}

} // namespace mdem
