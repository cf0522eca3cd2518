// Lexer for the pbrt-v4 scene format (see tokenizer.h).
#include "scene/tokenizer.h"

#include <charconv>
#include <fstream>
#include <sstream>

namespace tessera {

namespace {

bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}
bool is_delimiter(char c) { return is_space(c) || c == '[' || c == ']' || c == '"' || c == '#'; }

}  // namespace

const char* token_kind_name(TokenKind kind) {
    switch (kind) {
        case TokenKind::kIdentifier:
            return "identifier";
        case TokenKind::kNumber:
            return "number";
        case TokenKind::kString:
            return "string";
        case TokenKind::kLBracket:
            return "\"[\"";
        case TokenKind::kRBracket:
            return "\"]\"";
        case TokenKind::kEnd:
            return "end of file";
    }
    return "?";
}

std::string describe_token(const Token& t) {
    switch (t.kind) {
        case TokenKind::kString:
            return "string \"" + t.text + "\"";
        case TokenKind::kNumber:
            return "number " + t.text;
        case TokenKind::kIdentifier:
            return "identifier " + t.text;
        default:
            return token_kind_name(t.kind);
    }
}

Tokenizer::Tokenizer(std::string text, std::string filename)
    : text_(std::move(text)), file_(std::move(filename)) {}

Tokenizer Tokenizer::from_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw SceneError({path, 0, 0}, "cannot open scene file \"" + path + "\"");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw SceneError({path, 0, 0}, "cannot read scene file \"" + path + "\"");
    return Tokenizer(ss.str(), path);
}

void Tokenizer::advance() {
    if (text_[pos_] == '\n') {
        ++line_;
        col_ = 1;
    } else {
        ++col_;
    }
    ++pos_;
}

const Token& Tokenizer::peek() {
    if (!peeked_) peeked_ = lex();
    return *peeked_;
}

Token Tokenizer::next() {
    if (peeked_) {
        Token t = std::move(*peeked_);
        peeked_.reset();
        return t;
    }
    return lex();
}

Token Tokenizer::lex() {
    // Skip white space and comments (a comment runs to the end of the line).
    while (pos_ < text_.size()) {
        if (is_space(cur())) {
            advance();
        } else if (cur() == '#') {
            while (pos_ < text_.size() && cur() != '\n') advance();
        } else {
            break;
        }
    }
    Token t;
    t.loc = {file_, line_, col_};
    if (pos_ >= text_.size()) return t;  // kEnd

    const char c = cur();
    if (c == '[' || c == ']') {
        t.kind = c == '[' ? TokenKind::kLBracket : TokenKind::kRBracket;
        t.text = std::string(1, c);
        advance();
        return t;
    }
    if (c == '"') {
        t.kind = TokenKind::kString;
        advance();
        for (;;) {
            // pbrt does not allow strings to span lines, so a newline means the closing quote
            // is missing; report it where the string starts, which is where the user looks.
            if (pos_ >= text_.size() || cur() == '\n')
                throw SceneError(t.loc, "unterminated string");
            char ch = cur();
            if (ch == '"') {
                advance();
                break;
            }
            if (ch == '\\') {
                const FileLoc esc_loc{file_, line_, col_};
                advance();
                if (pos_ >= text_.size() || cur() == '\n')
                    throw SceneError(t.loc, "unterminated string");
                switch (cur()) {
                    case '"':
                        ch = '"';
                        break;
                    case '\\':
                        ch = '\\';
                        break;
                    case 'n':
                        ch = '\n';
                        break;
                    case 't':
                        ch = '\t';
                        break;
                    case 'r':
                        ch = '\r';
                        break;
                    case 'b':
                        ch = '\b';
                        break;
                    case 'f':
                        ch = '\f';
                        break;
                    case '\'':
                        ch = '\'';
                        break;
                    default:
                        throw SceneError(esc_loc, std::string("invalid escape sequence \"\\") +
                                                      cur() + "\" in string");
                }
            }
            t.text.push_back(ch);
            advance();
        }
        return t;
    }

    // A bare word: number or identifier, up to the next delimiter.
    const size_t start = pos_;
    while (pos_ < text_.size() && !is_delimiter(cur())) advance();
    t.text = text_.substr(start, pos_ - start);
    const bool numeric_start = (c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.';
    if (!numeric_start) {
        t.kind = TokenKind::kIdentifier;
        return t;
    }
    // from_chars rejects a leading '+', which pbrt files may contain.
    const char* b = t.text.data();
    const char* e = b + t.text.size();
    if (b != e && *b == '+') ++b;
    double v = 0.0;
    const auto res = std::from_chars(b, e, v, std::chars_format::general);
    // from_chars also accepts "inf"/"nan" spellings; pbrt's grammar has no such numbers.
    const bool has_digit = t.text.find_first_of("0123456789") != std::string::npos;
    if (res.ec != std::errc() || res.ptr != e || !has_digit)
        throw SceneError(t.loc, "malformed number \"" + t.text + "\"");
    t.kind = TokenKind::kNumber;
    t.number = v;
    return t;
}

}  // namespace tessera
