#include "scene/tokenizer.h"

#include <charconv>
#include <system_error>

namespace kettle {

// --- Token ---------------------------------------------------------------------------------------

std::string Token::describe() const {
    switch (kind) {
    case Kind::String: return "string \"" + text + "\"";
    case Kind::LBracket: return "\"[\"";
    case Kind::RBracket: return "\"]\"";
    case Kind::Word: break;
    }
    return "\"" + text + "\"";
}

// --- Tokenizer -----------------------------------------------------------------------------------

namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

// pbrt-v4 ends a word at whitespace, a quote or a bracket (not at '#').
bool endsWord(char c) { return isSpace(c) || c == '"' || c == '[' || c == ']'; }

}  // namespace

Tokenizer::Tokenizer(std::string text, const std::string* file) : text_(std::move(text)), file_(file) {
    // A UTF-8 byte order mark is not part of the scene.
    if (text_.size() >= 3 && text_.compare(0, 3, "\xEF\xBB\xBF") == 0) pos_ = 3;
}

void Tokenizer::fail(int line, int col, const std::string& message) const {
    throw SceneError(SourceLoc{*file_, line, col}, message);
}

std::optional<Token> Tokenizer::next() {
    if (peeked_) {
        std::optional<Token> t = std::move(peeked_);
        peeked_.reset();
        return t;
    }
    return scan();
}

const Token* Tokenizer::peek() {
    if (!peeked_) peeked_ = scan();
    return peeked_ ? &*peeked_ : nullptr;
}

std::optional<Token> Tokenizer::scan() {
    const size_t n = text_.size();
    // Skip whitespace and comments, keeping line/col current.
    while (pos_ < n) {
        char c = text_[pos_];
        if (c == '\n') {
            ++pos_;
            ++line_;
            col_ = 1;
        } else if (isSpace(c)) {
            ++pos_;
            ++col_;
        } else if (c == '#') {
            while (pos_ < n && text_[pos_] != '\n') {
                ++pos_;
                ++col_;
            }
        } else {
            break;
        }
    }
    if (pos_ >= n) return std::nullopt;

    Token tok;
    tok.file = file_;
    tok.line = line_;
    tok.col = col_;
    char c = text_[pos_];

    if (c == '[' || c == ']') {
        tok.kind = c == '[' ? Token::Kind::LBracket : Token::Kind::RBracket;
        tok.text = std::string(1, c);
        ++pos_;
        ++col_;
        return tok;
    }

    if (c == '"') {
        tok.kind = Token::Kind::String;
        ++pos_;
        ++col_;
        while (true) {
            if (pos_ >= n) fail(tok.line, tok.col, "unterminated string");
            char s = text_[pos_];
            if (s == '"') {
                ++pos_;
                ++col_;
                break;
            }
            if (s == '\n') fail(tok.line, tok.col, "newline in string (strings cannot span lines)");
            if (s == '\\') {
                if (pos_ + 1 >= n) fail(tok.line, tok.col, "unterminated string");
                char e = text_[pos_ + 1];
                char out;
                switch (e) {
                case 'b': out = '\b'; break;
                case 'f': out = '\f'; break;
                case 'n': out = '\n'; break;
                case 'r': out = '\r'; break;
                case 't': out = '\t'; break;
                case '\\': out = '\\'; break;
                case '\'': out = '\''; break;
                case '"': out = '"'; break;
                default:
                    if (e == '\n') fail(tok.line, tok.col, "newline in string (strings cannot span lines)");
                    fail(line_, col_, std::string("unknown escape sequence \"\\") + e + "\" in string");
                }
                tok.text += out;
                pos_ += 2;
                col_ += 2;
                continue;
            }
            tok.text += s;
            ++pos_;
            ++col_;
        }
        return tok;
    }

    tok.kind = Token::Kind::Word;
    size_t start = pos_;
    while (pos_ < n && !endsWord(text_[pos_])) {
        ++pos_;
        ++col_;
    }
    tok.text = text_.substr(start, pos_ - start);
    return tok;
}

// --- TokenStream ---------------------------------------------------------------------------------

void TokenStream::push(std::string text, const std::string& fileName) {
    names_.push_back(fileName);
    stack_.push_back(std::make_unique<Tokenizer>(std::move(text), &names_.back()));
}

void TokenStream::dropFinished() {
    // A finished include gives way to the file that included it.
    while (stack_.size() > 1 && stack_.back()->peek() == nullptr) stack_.pop_back();
}

const Token* TokenStream::peek() {
    if (stack_.empty()) return nullptr;
    dropFinished();
    return stack_.back()->peek();
}

std::optional<Token> TokenStream::next() {
    if (stack_.empty()) return std::nullopt;
    dropFinished();
    return stack_.back()->next();
}

// --- Numbers -------------------------------------------------------------------------------------

bool looksNumeric(const std::string& s) {
    if (s.empty()) return false;
    char c = s[0];
    return (c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.';
}

NumberStatus parseDouble(const std::string& s, double& out) {
    if (s.empty()) return NumberStatus::Malformed;
    // Only decimal notation: this rules out "inf", "nan" and hex floats, which from_chars takes.
    for (char c : s) {
        bool ok = (c >= '0' && c <= '9') || c == '.' || c == 'e' || c == 'E' || c == '+' || c == '-';
        if (!ok) return NumberStatus::Malformed;
    }
    const char* first = s.data();
    const char* last = s.data() + s.size();
    if (*first == '+') {
        ++first;  // from_chars does not accept a leading '+'
        if (first == last || *first == '+' || *first == '-') return NumberStatus::Malformed;
    }
    double v = 0.0;
    auto [ptr, ec] = std::from_chars(first, last, v, std::chars_format::general);
    if (ec == std::errc::result_out_of_range) {
        // from_chars reports underflow too; a negative exponent means the value is merely tiny.
        size_t e = s.find_first_of("eE");
        if (e != std::string::npos && e + 1 < s.size() && s[e + 1] == '-') {
            out = s[0] == '-' ? -0.0 : 0.0;
            return NumberStatus::Ok;
        }
        return NumberStatus::OutOfRange;
    }
    if (ec != std::errc() || ptr != last) return NumberStatus::Malformed;
    out = v;
    return NumberStatus::Ok;
}

NumberStatus parseInteger(const std::string& s, long long min, long long max, long long& out) {
    if (s.empty()) return NumberStatus::Malformed;
    const char* first = s.data();
    const char* last = s.data() + s.size();
    if (*first == '+') ++first;
    if (first == last) return NumberStatus::Malformed;
    for (const char* p = (*first == '-') ? first + 1 : first; p < last; ++p)
        if (*p < '0' || *p > '9') return NumberStatus::Malformed;
    long long v = 0;
    auto [ptr, ec] = std::from_chars(first, last, v);
    if (ec == std::errc::result_out_of_range) return NumberStatus::OutOfRange;
    if (ec != std::errc() || ptr != last) return NumberStatus::Malformed;
    if (v < min || v > max) return NumberStatus::OutOfRange;
    out = v;
    return NumberStatus::Ok;
}

}  // namespace kettle
