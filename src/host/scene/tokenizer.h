// Tokens of the pbrt-v4 scene format, and a stream of them across Include'd files.
//
// Rules (pbrt-v4): whitespace separates tokens; '[' and ']' are tokens on their own; '#' starts a
// comment that runs to the end of the line; "..." is a string with C-like escapes and no raw
// newline. Everything else is a word (directive names, numbers, bare true/false).
#pragma once

#include "scene/scene.h"

#include <cstddef>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace kettle {

struct Token {
    enum class Kind { Word, String, LBracket, RBracket };
    Kind kind = Kind::Word;
    std::string text;  // a word as written; a string's contents with escapes resolved
    // Location. `file` points at a name owned by the TokenStream (or whoever made the
    // Tokenizer), so a token stays cheap to copy even for meshes written inline with millions of
    // numbers; SourceLoc copies the name when an error or a mesh needs it.
    const std::string* file = nullptr;
    int line = 0;
    int col = 0;

    SourceLoc loc() const { return SourceLoc{file ? *file : std::string(), line, col}; }
    // How the token reads in a message: words as is, strings quoted.
    std::string describe() const;
};

// Splits one file's text into tokens. Throws SceneError on a malformed string.
class Tokenizer {
public:
    // `file` must outlive the tokenizer and every token it returns.
    Tokenizer(std::string text, const std::string* file);

    std::optional<Token> next();
    const Token* peek();

private:
    std::optional<Token> scan();
    [[noreturn]] void fail(int line, int col, const std::string& message) const;

    std::string text_;
    const std::string* file_;
    size_t pos_ = 0;
    int line_ = 1;
    int col_ = 1;
    std::optional<Token> peeked_;
};

// The tokens of a main file and the files it includes, as one sequence: when an included file
// ends, the including file continues where it left off.
class TokenStream {
public:
    // Starts reading `text` (named `fileName` in locations) before whatever remains.
    void push(std::string text, const std::string& fileName);

    std::optional<Token> next();
    const Token* peek();

    // How many files are open (1 = just the main file).
    size_t depth() const { return stack_.size(); }

private:
    void dropFinished();

    std::vector<std::unique_ptr<Tokenizer>> stack_;
    std::deque<std::string> names_;  // deque: stable addresses for Token::file
};

// --- Numbers -------------------------------------------------------------------------------------
// Strict parsing shared by the scene parser and the ASCII PLY reader: the whole text must be the
// number (no trailing junk), and "inf"/"nan" are not numbers.

// True if the text could only be meant as a number (starts with a digit, sign or point).
bool looksNumeric(const std::string& s);

enum class NumberStatus { Ok, Malformed, OutOfRange };

// A finite double. OutOfRange for values that overflow double.
NumberStatus parseDouble(const std::string& s, double& out);
// An integer written without '.', 'e' or 'E', in [min, max].
NumberStatus parseInteger(const std::string& s, long long min, long long max, long long& out);

}  // namespace kettle
