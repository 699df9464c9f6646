//! Arithmetic expressions of one parameter `t`, for parametric paths in study files
//! (e.g. the SOFM paper's Eq. 27: `x = "100*sin(t) + 350"`).
//!
//! Grammar: numbers, `t`, `pi`, `e`, `+ - * / ^` (power, right-associative), unary minus,
//! parentheses and the functions `sin cos tan asin acos atan sqrt exp ln abs`. Parsed once
//! into a tree, evaluated many times.
//!
//! The parser and the evaluator recurse, so the input is bounded before either runs: at most
//! [`MAX_EXPR_LEN`] characters and [`MAX_EXPR_DEPTH`] levels of nesting (parentheses, unary
//! signs, powers, calls and terms of one sum or product each count one level).

use crate::error::{Result, invalid};

/// The longest expression, in bytes.
pub const MAX_EXPR_LEN: usize = 4096;

/// The deepest nesting of an expression's tree (see the module documentation).
pub const MAX_EXPR_DEPTH: usize = 256;

/// A parsed expression of `t`.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A constant.
    Num(f64),
    /// The parameter `t`.
    T,
    /// `-a`.
    Neg(Box<Expr>),
    /// `a op b`.
    Bin(char, Box<Expr>, Box<Expr>),
    /// `f(a)`.
    Call(Func, Box<Expr>),
}

/// A function of one argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    /// sin.
    Sin,
    /// cos.
    Cos,
    /// tan.
    Tan,
    /// asin.
    Asin,
    /// acos.
    Acos,
    /// atan.
    Atan,
    /// Square root.
    Sqrt,
    /// exp.
    Exp,
    /// Natural logarithm.
    Ln,
    /// Absolute value.
    Abs,
}

impl Func {
    fn from_name(s: &str) -> Option<Self> {
        Some(match s {
            "sin" => Self::Sin,
            "cos" => Self::Cos,
            "tan" => Self::Tan,
            "asin" => Self::Asin,
            "acos" => Self::Acos,
            "atan" => Self::Atan,
            "sqrt" => Self::Sqrt,
            "exp" => Self::Exp,
            "ln" => Self::Ln,
            "abs" => Self::Abs,
            _ => return None,
        })
    }

    fn apply(self, v: f64) -> f64 {
        match self {
            Self::Sin => v.sin(),
            Self::Cos => v.cos(),
            Self::Tan => v.tan(),
            Self::Asin => v.asin(),
            Self::Acos => v.acos(),
            Self::Atan => v.atan(),
            Self::Sqrt => v.sqrt(),
            Self::Exp => v.exp(),
            Self::Ln => v.ln(),
            Self::Abs => v.abs(),
        }
    }
}

impl Expr {
    /// Parses `src`; `field` names it in errors.
    pub fn parse(src: &str, field: &str) -> Result<Self> {
        if src.len() > MAX_EXPR_LEN {
            return Err(invalid(
                field,
                format!(
                    "the expression has {} characters, more than the {MAX_EXPR_LEN} allowed: write a shorter \
                     expression (e.g. `200*t` for a sum of 200 `t`)",
                    src.len()
                ),
            ));
        }
        let mut p = Parser { s: src.as_bytes(), i: 0, field, src, depth: 0 };
        let e = p.sum()?;
        p.skip_ws();
        if p.i < p.s.len() {
            return Err(p.error("unexpected text"));
        }
        Ok(e)
    }

    /// The value at `t`.
    pub fn eval(&self, t: f64) -> f64 {
        match self {
            Self::Num(v) => *v,
            Self::T => t,
            Self::Neg(a) => -a.eval(t),
            Self::Bin(op, a, b) => {
                let (a, b) = (a.eval(t), b.eval(t));
                match op {
                    '+' => a + b,
                    '-' => a - b,
                    '*' => a * b,
                    '/' => a / b,
                    _ => a.powf(b),
                }
            }
            Self::Call(f, a) => f.apply(a.eval(t)),
        }
    }
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
    field: &'a str,
    src: &'a str,
    /// The nesting depth of the node being parsed (bounded by [`MAX_EXPR_DEPTH`]).
    depth: usize,
}

impl Parser<'_> {
    fn error(&self, what: &str) -> crate::error::Error {
        invalid(
            self.field,
            format!(
                "{what} at character {} of \"{}\": write an expression of t with numbers, + - * / ^, \
                 parentheses, pi and sin cos tan asin acos atan sqrt exp ln abs",
                self.i + 1,
                self.src
            ),
        )
    }

    /// Enters one level of nesting; refuses past [`MAX_EXPR_DEPTH`] (the tree is evaluated and
    /// dropped recursively, so its depth bounds the stack).
    fn enter(&mut self) -> Result<()> {
        self.depth += 1;
        if self.depth > MAX_EXPR_DEPTH {
            return Err(invalid(
                self.field,
                format!(
                    "the expression nests more than {MAX_EXPR_DEPTH} levels deep (parentheses, signs, powers, \
                     calls or terms of one sum) at character {}: write it with fewer levels",
                    self.i + 1
                ),
            ));
        }
        Ok(())
    }

    fn skip_ws(&mut self) {
        while self.i < self.s.len() && self.s[self.i].is_ascii_whitespace() {
            self.i += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.skip_ws();
        self.s.get(self.i).copied()
    }

    fn sum(&mut self) -> Result<Expr> {
        let depth = self.depth;
        let mut a = self.product()?;
        while let Some(c @ (b'+' | b'-')) = self.peek() {
            self.i += 1;
            // Each term deepens the left-nested tree by one level.
            self.enter()?;
            let b = self.product()?;
            a = Expr::Bin(c as char, Box::new(a), Box::new(b));
        }
        self.depth = depth;
        Ok(a)
    }

    fn product(&mut self) -> Result<Expr> {
        let depth = self.depth;
        let mut a = self.unary()?;
        while let Some(c @ (b'*' | b'/')) = self.peek() {
            self.i += 1;
            self.enter()?;
            let b = self.unary()?;
            a = Expr::Bin(c as char, Box::new(a), Box::new(b));
        }
        self.depth = depth;
        Ok(a)
    }

    fn unary(&mut self) -> Result<Expr> {
        let depth = self.depth;
        let e = match self.peek() {
            Some(b'-') => {
                self.i += 1;
                self.enter()?;
                Expr::Neg(Box::new(self.unary()?))
            }
            Some(b'+') => {
                self.i += 1;
                self.enter()?;
                self.unary()?
            }
            _ => self.power()?,
        };
        self.depth = depth;
        Ok(e)
    }

    fn power(&mut self) -> Result<Expr> {
        let base = self.atom()?;
        if self.peek() == Some(b'^') {
            self.i += 1;
            let depth = self.depth;
            self.enter()?;
            let exp = self.unary()?;
            self.depth = depth;
            return Ok(Expr::Bin('^', Box::new(base), Box::new(exp)));
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<Expr> {
        match self.peek() {
            Some(b'(') => {
                self.i += 1;
                let depth = self.depth;
                self.enter()?;
                let e = self.sum()?;
                if self.peek() != Some(b')') {
                    return Err(self.error("missing `)`"));
                }
                self.i += 1;
                self.depth = depth;
                Ok(e)
            }
            Some(c) if c.is_ascii_digit() || c == b'.' => {
                let start = self.i;
                while self.i < self.s.len() && (self.s[self.i].is_ascii_digit() || self.s[self.i] == b'.') {
                    self.i += 1;
                }
                if self.i < self.s.len() && (self.s[self.i] == b'e' || self.s[self.i] == b'E') {
                    let save = self.i;
                    self.i += 1;
                    if self.i < self.s.len() && (self.s[self.i] == b'+' || self.s[self.i] == b'-') {
                        self.i += 1;
                    }
                    if self.i < self.s.len() && self.s[self.i].is_ascii_digit() {
                        while self.i < self.s.len() && self.s[self.i].is_ascii_digit() {
                            self.i += 1;
                        }
                    } else {
                        self.i = save;
                    }
                }
                let text = std::str::from_utf8(&self.s[start..self.i]).unwrap_or("");
                text.parse::<f64>().map(Expr::Num).map_err(|_| self.error("malformed number"))
            }
            Some(c) if c.is_ascii_alphabetic() => {
                let start = self.i;
                while self.i < self.s.len() && self.s[self.i].is_ascii_alphanumeric() {
                    self.i += 1;
                }
                let name = std::str::from_utf8(&self.s[start..self.i]).unwrap_or("");
                match name {
                    "t" => Ok(Expr::T),
                    "pi" => Ok(Expr::Num(std::f64::consts::PI)),
                    "e" => Ok(Expr::Num(std::f64::consts::E)),
                    _ => {
                        let Some(f) = Func::from_name(name) else {
                            self.i = start;
                            return Err(self.error(&format!("unknown name `{name}`")));
                        };
                        if self.peek() != Some(b'(') {
                            return Err(self.error(&format!("`{name}` needs an argument in parentheses")));
                        }
                        let depth = self.depth;
                        self.enter()?;
                        let arg = self.atom()?;
                        self.depth = depth;
                        Ok(Expr::Call(f, Box::new(arg)))
                    }
                }
            }
            Some(_) => Err(self.error("unexpected character")),
            None => Err(self.error("unexpected end")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(s: &str, t: f64) -> f64 {
        Expr::parse(s, "x").unwrap().eval(t)
    }

    #[test]
    fn evaluates_the_sofm_path_and_precedence() {
        // Eq. 27 of the SOFM paper at t = 1.396: closed form.
        let t = 1.396f64;
        assert_eq!(ev("100*sin(t) + 350", t), 100.0 * t.sin() + 350.0);
        assert_eq!(ev("10*t + 645", t), 10.0 * t + 645.0);
        assert_eq!(ev("4*pi", 0.0), 4.0 * std::f64::consts::PI);
        assert_eq!(ev("2 + 3*4^2", 0.0), 50.0);
        assert_eq!(ev("-2^2", 0.0), -4.0);
        assert_eq!(ev("2^3^2", 0.0), 512.0);
        assert_eq!(ev("(1 - t)/2", 3.0), -1.0);
        assert_eq!(ev("1.5e-3 * t", 2.0), 3e-3);
        assert_eq!(ev("sqrt(abs(-16))", 0.0), 4.0);
    }

    #[test]
    fn errors_name_the_problem() {
        for (s, what) in [
            ("2 +", "unexpected end"),
            ("sinus(t)", "unknown name"),
            ("(t", "missing"),
            ("t t", "unexpected text"),
            ("sin t", "argument"),
        ] {
            let e = Expr::parse(s, "path.curve.x").unwrap_err().to_string();
            assert!(e.contains(what) && e.contains("path.curve.x"), "{s}: {e}");
        }
    }

    #[test]
    fn deep_and_long_input_is_refused_not_a_stack_overflow() {
        // The reproducers of the crashes: 12,000 parentheses, 100,000 unary minuses, a sum of
        // 200,000 terms. Each overflowed the stack before the bounds; each must name the limit.
        let deep = format!("{}t{}", "(".repeat(12_000), ")".repeat(12_000));
        let minus = format!("{}t", "-".repeat(100_000));
        let sum = vec!["t"; 200_000].join("+");
        for s in [&deep, &minus, &sum] {
            let e = Expr::parse(s, "path.curve.x").unwrap_err().to_string();
            assert!(e.contains("path.curve.x") && e.contains(&MAX_EXPR_LEN.to_string()), "{e}");
        }
        // Within the length bound, nesting past the depth bound is refused the same way.
        for s in [
            format!("{}t{}", "(".repeat(300), ")".repeat(300)),
            format!("{}t", "-".repeat(300)),
            vec!["t"; 300].join("+"),
            vec!["t"; 300].join("*"),
            vec!["t"; 300].join("^"),
            format!("{}t{}", "sin(".repeat(300), ")".repeat(300)),
        ] {
            let e = Expr::parse(&s, "path.curve.x").unwrap_err().to_string();
            assert!(e.contains(&format!("more than {MAX_EXPR_DEPTH} levels")), "{e}");
        }
        // Just within the bound it parses and evaluates: a sum of 250 t is 250·t exactly (every
        // partial sum k·t is an integer multiple of t = 1, exact in binary).
        assert_eq!(ev(&vec!["t"; 250].join("+"), 1.0), 250.0);
        let nested = format!("{}t{}", "(".repeat(250), ")".repeat(250));
        assert_eq!(ev(&nested, 2.5), 2.5);
    }
}
