//! The expression DAG: hash-consed scalar nodes (identical subtrees are one node, so
//! common subexpressions are shared by construction), simplified as they are built
//! (constant folding, 0/1 rules), and differentiated symbolically with memoisation.
//! Random draws are the one exception to sharing: every call site is its own node.

use std::collections::HashMap;

pub type Id = usize;

/// A leaf that is read from the component's arguments.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Leaf {
    Time,
    State(usize),
    Input(usize),
    Switch(usize),
    /// Sample state number `i` (counted from the first sample state).
    Sample(usize),
    /// Scalar `element` of parameter number `param`.
    Param {
        param: usize,
        element: usize,
    },
    /// Value `k` of those a flattened model holds between calls (`crate::hold`).
    Held(usize),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Func {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sqrt,
    Exp,
    Ln,
    Abs,
    /// Derivative of `abs`: 1 for x >= 0, -1 otherwise.
    Sign,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Func2 {
    Atan2,
    Hypot,
    Powf,
    Min,
    Max,
}

/// A random draw: `normal()` or `uniform()`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Draw {
    Normal,
    Uniform,
}

impl Draw {
    /// How it is written in equations.
    pub fn call(self) -> &'static str {
        match self {
            Draw::Normal => "normal()",
            Draw::Uniform => "uniform()",
        }
    }

    /// Its mean: the value it takes where no stream is at hand (the sample Jacobian).
    pub fn mean(self) -> f64 {
        match self {
            Draw::Normal => 0.0,
            Draw::Uniform => 0.5,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Cmp {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
}

impl Cmp {
    /// `x op y`, as the generated code finds it.
    pub fn holds(self, x: f64, y: f64) -> bool {
        match self {
            Cmp::Lt => x < y,
            Cmp::Le => x <= y,
            Cmp::Gt => x > y,
            Cmp::Ge => x >= y,
            Cmp::Eq => x == y,
            Cmp::Ne => x != y,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Node {
    /// f64 bits, so that nodes hash.
    Const(u64),
    Leaf(Leaf),
    /// The draw of call site `site` (numbered in source order): distinct sites are
    /// distinct nodes, so two draws are never shared.
    Draw(Draw, usize),
    Add(Id, Id),
    Sub(Id, Id),
    Mul(Id, Id),
    Div(Id, Id),
    Neg(Id),
    Call(Func, Id),
    Call2(Func2, Id, Id),
    Powi(Id, i32),
    /// Boolean nodes: comparisons and logic.
    Cmp(Cmp, Id, Id),
    And(Id, Id),
    Or(Id, Id),
    Not(Id),
    /// `if cond { a } else { b }`.
    Select(Id, Id, Id),
    /// Column `col` of table parameter `param` at `arg`, and its slope.
    Lookup {
        param: usize,
        col: usize,
        arg: Id,
    },
    Slope {
        param: usize,
        col: usize,
        arg: Id,
    },
    /// Function `col` of 2-D table parameter `param` at `(a1, a2)`, and its slope
    /// with respect to the first (`wrt` 1) or second (`wrt` 2) argument.
    Lookup2 {
        param: usize,
        col: usize,
        a1: Id,
        a2: Id,
    },
    Slope2 {
        param: usize,
        col: usize,
        a1: Id,
        a2: Id,
        wrt: u8,
    },
}

impl Node {
    pub fn is_bool(&self) -> bool {
        matches!(
            self,
            Node::Cmp(..) | Node::And(..) | Node::Or(..) | Node::Not(..)
        )
    }
}

#[derive(Default, Clone)]
pub struct Graph {
    pub nodes: Vec<Node>,
    index: HashMap<Node, Id>,
    derivatives: HashMap<(Id, Leaf), Id>,
    /// The kind of every draw site, in site order.
    pub sites: Vec<Draw>,
    /// The lane of each site (`normal(k)`), or `None` for the instance's stream.
    pub lanes: Vec<Option<u32>>,
}

impl Graph {
    fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        let id = self.nodes.len();
        self.nodes.push(node);
        self.index.insert(node, id);
        id
    }

    pub fn constant(&mut self, value: f64) -> Id {
        // One zero: -0.0 and 0.0 are the same node.
        let value = if value == 0.0 { 0.0 } else { value };
        self.intern(Node::Const(value.to_bits()))
    }

    pub fn leaf(&mut self, leaf: Leaf) -> Id {
        self.intern(Node::Leaf(leaf))
    }

    /// A new draw site, from the instance's stream or from one of its lanes.
    pub fn draw(&mut self, draw: Draw, lane: Option<u32>) -> Id {
        let site = self.sites.len();
        self.sites.push(draw);
        self.lanes.push(lane);
        self.intern(Node::Draw(draw, site))
    }

    /// The first draw the roots depend on, if any.
    pub fn draw_in(&self, roots: &[Id]) -> Option<Draw> {
        if self.sites.is_empty() {
            return None;
        }
        self.cone(roots)
            .into_iter()
            .find_map(|id| match self.nodes[id] {
                Node::Draw(draw, _) => Some(draw),
                _ => None,
            })
    }

    pub fn value_of(&self, id: Id) -> Option<f64> {
        match self.nodes[id] {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    fn is(&self, id: Id, value: f64) -> bool {
        self.value_of(id) == Some(value)
    }

    pub fn add(&mut self, a: Id, b: Id) -> Id {
        match (self.value_of(a), self.value_of(b)) {
            (Some(x), Some(y)) => self.constant(x + y),
            (Some(0.0), _) => b,
            (_, Some(0.0)) => a,
            _ => match self.nodes[b] {
                Node::Neg(nb) => self.sub(a, nb),
                // canonical order, so that a + b and b + a are one node
                _ => self.intern(Node::Add(a.min(b), a.max(b))),
            },
        }
    }

    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        match (self.value_of(a), self.value_of(b)) {
            (Some(x), Some(y)) => self.constant(x - y),
            (Some(0.0), _) => self.neg(b),
            (_, Some(0.0)) => a,
            _ if a == b => self.constant(0.0),
            _ => self.intern(Node::Sub(a, b)),
        }
    }

    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        match (self.value_of(a), self.value_of(b)) {
            (Some(x), Some(y)) => self.constant(x * y),
            (Some(x), _) | (_, Some(x)) if x == 0.0 => self.constant(0.0),
            (Some(1.0), _) => b,
            (_, Some(1.0)) => a,
            (Some(-1.0), _) => self.neg(b),
            (_, Some(-1.0)) => self.neg(a),
            _ => self.intern(Node::Mul(a.min(b), a.max(b))),
        }
    }

    pub fn div(&mut self, a: Id, b: Id) -> Id {
        match (self.value_of(a), self.value_of(b)) {
            (Some(x), Some(y)) if y != 0.0 => self.constant(x / y),
            (Some(0.0), _) => self.constant(0.0),
            (_, Some(1.0)) => a,
            _ => self.intern(Node::Div(a, b)),
        }
    }

    /// `a / b` in a derivative: `a * (1/b)`. Every derivative of one quotient divides
    /// by the same denominator, once per variable; its reciprocal is one node shared by
    /// all of them, so a Jacobian pays one division per denominator, not one per entry.
    fn over(&mut self, a: Id, b: Id) -> Id {
        let one = self.constant(1.0);
        let reciprocal = self.div(one, b);
        self.mul(a, reciprocal)
    }

    pub fn neg(&mut self, a: Id) -> Id {
        match self.nodes[a] {
            Node::Const(bits) => self.constant(-f64::from_bits(bits)),
            Node::Neg(inner) => inner,
            Node::Sub(x, y) => self.sub(y, x),
            _ => self.intern(Node::Neg(a)),
        }
    }

    pub fn call(&mut self, f: Func, a: Id) -> Id {
        if let Some(x) = self.value_of(a) {
            return self.constant(eval_func(f, x));
        }
        self.intern(Node::Call(f, a))
    }

    pub fn call2(&mut self, f: Func2, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.value_of(a), self.value_of(b)) {
            return self.constant(eval_func2(f, x, y));
        }
        self.intern(Node::Call2(f, a, b))
    }

    pub fn powi(&mut self, a: Id, n: i32) -> Id {
        match n {
            0 => self.constant(1.0),
            1 => a,
            _ => match self.value_of(a) {
                Some(x) => self.constant(x.powi(n)),
                None => self.intern(Node::Powi(a, n)),
            },
        }
    }

    pub fn cmp(&mut self, op: Cmp, a: Id, b: Id) -> Id {
        self.intern(Node::Cmp(op, a, b))
    }

    pub fn and(&mut self, a: Id, b: Id) -> Id {
        self.intern(Node::And(a, b))
    }

    pub fn or(&mut self, a: Id, b: Id) -> Id {
        self.intern(Node::Or(a, b))
    }

    pub fn not(&mut self, a: Id) -> Id {
        self.intern(Node::Not(a))
    }

    pub fn select(&mut self, cond: Id, a: Id, b: Id) -> Id {
        match self.truth(cond) {
            Some(true) => a,
            Some(false) => b,
            None if a == b => a,
            None => self.intern(Node::Select(cond, a, b)),
        }
    }

    /// The value of a truth node of numbers alone (a flattened model's fixed values,
    /// `axs != 0` with `axs` fixed), as the generated code would find it.
    pub fn truth(&self, id: Id) -> Option<bool> {
        match self.nodes[id] {
            Node::Cmp(op, a, b) => {
                let (x, y) = (self.value_of(a)?, self.value_of(b)?);
                Some(op.holds(x, y))
            }
            Node::And(a, b) => match (self.truth(a), self.truth(b)) {
                (Some(false), _) | (_, Some(false)) => Some(false),
                (Some(true), Some(true)) => Some(true),
                _ => None,
            },
            Node::Or(a, b) => match (self.truth(a), self.truth(b)) {
                (Some(true), _) | (_, Some(true)) => Some(true),
                (Some(false), Some(false)) => Some(false),
                _ => None,
            },
            Node::Not(a) => self.truth(a).map(|t| !t),
            _ => None,
        }
    }

    pub fn lookup(&mut self, param: usize, col: usize, arg: Id) -> Id {
        self.intern(Node::Lookup { param, col, arg })
    }

    pub fn lookup2(&mut self, param: usize, col: usize, a1: Id, a2: Id) -> Id {
        self.intern(Node::Lookup2 { param, col, a1, a2 })
    }

    pub fn slope(&mut self, param: usize, col: usize, arg: Id) -> Id {
        self.intern(Node::Slope { param, col, arg })
    }

    pub fn slope2(&mut self, param: usize, col: usize, a1: Id, a2: Id, wrt: u8) -> Id {
        self.intern(Node::Slope2 {
            param,
            col,
            a1,
            a2,
            wrt,
        })
    }

    /// d node / d leaf, memoised; `Const(0)` where structurally zero.
    pub fn derivative(&mut self, id: Id, var: Leaf) -> Id {
        if let Some(&d) = self.derivatives.get(&(id, var)) {
            return d;
        }
        let d = self.derive(id, var);
        self.derivatives.insert((id, var), d);
        d
    }

    fn derive(&mut self, id: Id, var: Leaf) -> Id {
        let zero = self.constant(0.0);
        match self.nodes[id] {
            // A draw is a constant of the instant: it does not depend on any variable.
            Node::Const(_) | Node::Draw(..) => zero,
            Node::Leaf(leaf) => self.constant(if leaf == var { 1.0 } else { 0.0 }),
            Node::Add(a, b) => {
                let (da, db) = (self.derivative(a, var), self.derivative(b, var));
                self.add(da, db)
            }
            Node::Sub(a, b) => {
                let (da, db) = (self.derivative(a, var), self.derivative(b, var));
                self.sub(da, db)
            }
            Node::Mul(a, b) => {
                let (da, db) = (self.derivative(a, var), self.derivative(b, var));
                let left = self.mul(da, b);
                let right = self.mul(a, db);
                self.add(left, right)
            }
            Node::Div(a, b) => {
                // (a/b)' = (a' - (a/b) b') / b
                let (da, db) = (self.derivative(a, var), self.derivative(b, var));
                let ratio_db = self.mul(id, db);
                let numerator = self.sub(da, ratio_db);
                self.over(numerator, b)
            }
            Node::Neg(a) => {
                let da = self.derivative(a, var);
                self.neg(da)
            }
            Node::Call(f, a) => {
                let da = self.derivative(a, var);
                if self.is(da, 0.0) {
                    return zero;
                }
                let outer = self.func_derivative(f, a, id);
                self.mul(outer, da)
            }
            Node::Call2(f, a, b) => {
                let (da, db) = (self.derivative(a, var), self.derivative(b, var));
                if self.is(da, 0.0) && self.is(db, 0.0) {
                    return zero;
                }
                self.func2_derivative(f, a, b, id, da, db)
            }
            Node::Powi(a, n) => {
                let da = self.derivative(a, var);
                if self.is(da, 0.0) {
                    return zero;
                }
                let factor = self.constant(n as f64);
                let lower = self.powi(a, n - 1);
                let outer = self.mul(factor, lower);
                self.mul(outer, da)
            }
            Node::Cmp(..) | Node::And(..) | Node::Or(..) | Node::Not(..) => zero,
            Node::Select(cond, a, b) => {
                let (da, db) = (self.derivative(a, var), self.derivative(b, var));
                self.select(cond, da, db)
            }
            Node::Lookup { param, col, arg } => {
                let darg = self.derivative(arg, var);
                if self.is(darg, 0.0) {
                    return zero;
                }
                let slope = self.intern(Node::Slope { param, col, arg });
                self.mul(slope, darg)
            }
            // Piecewise linear: the slope is constant on each segment.
            Node::Slope { .. } => zero,
            Node::Lookup2 { param, col, a1, a2 } => {
                let (d1, d2) = (self.derivative(a1, var), self.derivative(a2, var));
                let mut total = zero;
                for (wrt, d) in [(1, d1), (2, d2)] {
                    if !self.is(d, 0.0) {
                        let slope = self.intern(Node::Slope2 {
                            param,
                            col,
                            a1,
                            a2,
                            wrt,
                        });
                        let term = self.mul(slope, d);
                        total = self.add(total, term);
                    }
                }
                total
            }
            // Jacobians differentiate once, so a slope is never differentiated; the
            // bilinear cross term would belong here if that changed.
            Node::Slope2 { .. } => zero,
        }
    }

    /// d f(a) / da, given `id` = f(a) for reuse.
    pub fn func_derivative(&mut self, f: Func, a: Id, id: Id) -> Id {
        let one = self.constant(1.0);
        match f {
            Func::Sin => self.call(Func::Cos, a),
            Func::Cos => {
                let s = self.call(Func::Sin, a);
                self.neg(s)
            }
            Func::Tan => {
                let t2 = self.powi(id, 2);
                self.add(one, t2)
            }
            Func::Asin | Func::Acos => {
                let a2 = self.powi(a, 2);
                let rest = self.sub(one, a2);
                let root = self.call(Func::Sqrt, rest);
                let d = self.div(one, root);
                if f == Func::Asin {
                    d
                } else {
                    self.neg(d)
                }
            }
            Func::Atan => {
                let a2 = self.powi(a, 2);
                let denominator = self.add(one, a2);
                self.div(one, denominator)
            }
            Func::Sqrt => {
                let two = self.constant(2.0);
                let denominator = self.mul(two, id);
                self.div(one, denominator)
            }
            Func::Exp => id,
            Func::Ln => self.div(one, a),
            Func::Abs => self.call(Func::Sign, a),
            Func::Sign => self.constant(0.0),
        }
    }

    pub fn func2_derivative(&mut self, f: Func2, a: Id, b: Id, id: Id, da: Id, db: Id) -> Id {
        match f {
            Func2::Atan2 => {
                // atan2(y = a, x = b): (x dy - y dx) / (x^2 + y^2)
                let x_dy = self.mul(b, da);
                let y_dx = self.mul(a, db);
                let numerator = self.sub(x_dy, y_dx);
                let (a2, b2) = (self.powi(a, 2), self.powi(b, 2));
                let denominator = self.add(a2, b2);
                self.over(numerator, denominator)
            }
            Func2::Hypot => {
                let (a_da, b_db) = (self.mul(a, da), self.mul(b, db));
                let numerator = self.add(a_da, b_db);
                self.over(numerator, id)
            }
            Func2::Powf => {
                // (a^b)' = a^b (b' ln a + b a'/a)
                let ln_a = self.call(Func::Ln, a);
                let left = self.mul(db, ln_a);
                let b_da = self.mul(b, da);
                let right = self.over(b_da, a);
                let inner = if self.is(db, 0.0) {
                    right
                } else {
                    self.add(left, right)
                };
                self.mul(id, inner)
            }
            Func2::Min | Func2::Max => {
                let op = if f == Func2::Min { Cmp::Le } else { Cmp::Ge };
                let cond = self.cmp(op, a, b);
                self.select(cond, da, db)
            }
        }
    }

    /// Every node reachable from `roots`, in topological order (children first).
    pub fn cone(&self, roots: &[Id]) -> Vec<Id> {
        let mut live = vec![false; self.nodes.len()];
        let mut stack: Vec<Id> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if live[id] {
                continue;
            }
            live[id] = true;
            stack.extend(self.children(id));
        }
        // Children are always created before their parents, so id order is topological.
        (0..self.nodes.len()).filter(|&id| live[id]).collect()
    }

    pub fn children(&self, id: Id) -> Vec<Id> {
        match self.nodes[id] {
            Node::Const(_) | Node::Leaf(_) | Node::Draw(..) => vec![],
            Node::Neg(a) | Node::Call(_, a) | Node::Powi(a, _) | Node::Not(a) => vec![a],
            Node::Lookup { arg, .. } | Node::Slope { arg, .. } => vec![arg],
            Node::Lookup2 { a1, a2, .. } | Node::Slope2 { a1, a2, .. } => vec![a1, a2],
            Node::Add(a, b)
            | Node::Sub(a, b)
            | Node::Mul(a, b)
            | Node::Div(a, b)
            | Node::Call2(_, a, b)
            | Node::Cmp(_, a, b)
            | Node::And(a, b)
            | Node::Or(a, b) => vec![a, b],
            Node::Select(c, a, b) => vec![c, a, b],
        }
    }

    /// The values of `roots` with every leaf given by `leaf`, each node evaluated once
    /// (in the cone's topological order), as the generated code evaluates it: a draw
    /// is its mean, and a table lookup NaN (no table is known at compile time).
    /// Used for the initial values at the parameters' defaults.
    pub fn evaluate(&self, roots: &[Id], leaf: &dyn Fn(Leaf) -> f64) -> Vec<f64> {
        let mut values: HashMap<Id, f64> = HashMap::new();
        let b = |x: bool| if x { 1.0 } else { 0.0 };
        for id in self.cone(roots) {
            let v = |k: Id| values[&k];
            let value = match self.nodes[id] {
                Node::Const(bits) => f64::from_bits(bits),
                Node::Leaf(l) => leaf(l),
                Node::Draw(draw, _) => draw.mean(),
                Node::Add(a, c) => v(a) + v(c),
                Node::Sub(a, c) => v(a) - v(c),
                Node::Mul(a, c) => v(a) * v(c),
                Node::Div(a, c) => v(a) / v(c),
                Node::Neg(a) => -v(a),
                Node::Call(f, a) => eval_func(f, v(a)),
                Node::Call2(f, a, c) => eval_func2(f, v(a), v(c)),
                Node::Powi(a, n) => v(a).powi(n),
                Node::Cmp(op, a, c) => {
                    let (x, y) = (v(a), v(c));
                    b(op.holds(x, y))
                }
                Node::And(a, c) => b(v(a) != 0.0 && v(c) != 0.0),
                Node::Or(a, c) => b(v(a) != 0.0 || v(c) != 0.0),
                Node::Not(a) => b(v(a) == 0.0),
                Node::Select(c, a, d) => {
                    if v(c) != 0.0 {
                        v(a)
                    } else {
                        v(d)
                    }
                }
                Node::Lookup { .. }
                | Node::Slope { .. }
                | Node::Lookup2 { .. }
                | Node::Slope2 { .. } => f64::NAN,
            };
            values.insert(id, value);
        }
        roots.iter().map(|id| values[id]).collect()
    }

    /// Evaluate with all leaves given (for tests of the engine).
    #[cfg(test)]
    pub fn eval(&self, id: Id, leaf: &dyn Fn(Leaf) -> f64) -> f64 {
        let b = |x: bool| if x { 1.0 } else { 0.0 };
        match self.nodes[id] {
            Node::Const(bits) => f64::from_bits(bits),
            Node::Leaf(l) => leaf(l),
            Node::Draw(draw, _) => draw.mean(),
            Node::Add(a, c) => self.eval(a, leaf) + self.eval(c, leaf),
            Node::Sub(a, c) => self.eval(a, leaf) - self.eval(c, leaf),
            Node::Mul(a, c) => self.eval(a, leaf) * self.eval(c, leaf),
            Node::Div(a, c) => self.eval(a, leaf) / self.eval(c, leaf),
            Node::Neg(a) => -self.eval(a, leaf),
            Node::Call(f, a) => eval_func(f, self.eval(a, leaf)),
            Node::Call2(f, a, c) => eval_func2(f, self.eval(a, leaf), self.eval(c, leaf)),
            Node::Powi(a, n) => self.eval(a, leaf).powi(n),
            Node::Cmp(op, a, c) => {
                let (x, y) = (self.eval(a, leaf), self.eval(c, leaf));
                b(op.holds(x, y))
            }
            Node::And(a, c) => b(self.eval(a, leaf) != 0.0 && self.eval(c, leaf) != 0.0),
            Node::Or(a, c) => b(self.eval(a, leaf) != 0.0 || self.eval(c, leaf) != 0.0),
            Node::Not(a) => b(self.eval(a, leaf) == 0.0),
            Node::Select(c, a, d) => {
                if self.eval(c, leaf) != 0.0 {
                    self.eval(a, leaf)
                } else {
                    self.eval(d, leaf)
                }
            }
            Node::Lookup { .. }
            | Node::Slope { .. }
            | Node::Lookup2 { .. }
            | Node::Slope2 { .. } => f64::NAN,
        }
    }
}

pub fn eval_func(f: Func, x: f64) -> f64 {
    match f {
        Func::Sin => x.sin(),
        Func::Cos => x.cos(),
        Func::Tan => x.tan(),
        Func::Asin => x.asin(),
        Func::Acos => x.acos(),
        Func::Atan => x.atan(),
        Func::Sqrt => x.sqrt(),
        Func::Exp => x.exp(),
        Func::Ln => x.ln(),
        Func::Abs => x.abs(),
        Func::Sign => {
            if x >= 0.0 {
                1.0
            } else {
                -1.0
            }
        }
    }
}

pub fn eval_func2(f: Func2, x: f64, y: f64) -> f64 {
    match f {
        Func2::Atan2 => x.atan2(y),
        Func2::Hypot => x.hypot(y),
        Func2::Powf => x.powf(y),
        Func2::Min => x.min(y),
        Func2::Max => x.max(y),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const X: Leaf = Leaf::State(0);
    const Y: Leaf = Leaf::State(1);

    fn at(x: f64, y: f64) -> impl Fn(Leaf) -> f64 {
        move |l| {
            if l == X {
                x
            } else if l == Y {
                y
            } else {
                0.0
            }
        }
    }

    #[test]
    fn shares_common_subexpressions_and_folds_constants() {
        let mut g = Graph::default();
        let x = g.leaf(X);
        let y = g.leaf(Y);
        let s1 = g.add(x, y);
        let s2 = g.add(y, x);
        assert_eq!(s1, s2, "x + y and y + x are one node");
        let zero = g.constant(0.0);
        let one = g.constant(1.0);
        assert_eq!(g.mul(x, one), x);
        assert_eq!(g.mul(x, zero), zero);
        assert_eq!(g.add(x, zero), x);
        let two = g.constant(2.0);
        let three = g.constant(3.0);
        let five = g.add(two, three);
        assert_eq!(g.value_of(five), Some(5.0));
        let nx = g.neg(x);
        assert_eq!(g.neg(nx), x);
    }

    #[test]
    fn an_if_on_numbers_alone_is_decided_when_built() {
        // `if 2 != 0 && !(3 < 2) { x } else { y }` is x; `if x > 2 { x } else { y }`
        // stays a select.
        let mut g = Graph::default();
        let (x, y) = (g.leaf(X), g.leaf(Y));
        let (two, three, zero) = (g.constant(2.0), g.constant(3.0), g.constant(0.0));
        let ne = g.cmp(Cmp::Ne, two, zero);
        let lt = g.cmp(Cmp::Lt, three, two);
        let not = g.not(lt);
        let both = g.and(ne, not);
        assert_eq!(g.truth(both), Some(true));
        assert_eq!(g.select(both, x, y), x);
        assert_eq!(g.select(lt, x, y), y);
        let open = g.cmp(Cmp::Gt, x, two);
        assert_eq!(g.truth(open), None);
        let kept = g.select(open, x, y);
        assert_eq!(g.nodes[kept], Node::Select(open, x, y));
    }

    #[test]
    fn derivatives_match_calculus() {
        // f = sin(x) * y^3 + atan2(y, x);  df/dx = cos(x) y^3 - y/(x^2+y^2)
        let mut g = Graph::default();
        let (x, y) = (g.leaf(X), g.leaf(Y));
        let sx = g.call(Func::Sin, x);
        let y3 = g.powi(y, 3);
        let p = g.mul(sx, y3);
        let a = g.call2(Func2::Atan2, y, x);
        let f = g.add(p, a);
        let dfdx = g.derivative(f, X);
        let dfdy = g.derivative(f, Y);
        let (xv, yv) = (0.7f64, -1.3f64);
        let expected_dx = xv.cos() * yv.powi(3) - yv / (xv * xv + yv * yv);
        let expected_dy = 3.0 * xv.sin() * yv * yv + xv / (xv * xv + yv * yv);
        assert!((g.eval(dfdx, &at(xv, yv)) - expected_dx).abs() < 1e-14);
        assert!((g.eval(dfdy, &at(xv, yv)) - expected_dy).abs() < 1e-14);
        // d/d(input) is structurally zero
        let du = g.derivative(f, Leaf::Input(0));
        assert_eq!(g.value_of(du), Some(0.0));
    }

    #[test]
    fn quotient_and_functions() {
        // f = sqrt(x) / exp(y) + ln(x) * tan(y); check both partials at one point
        let mut g = Graph::default();
        let (x, y) = (g.leaf(X), g.leaf(Y));
        let (sx, ey) = (g.call(Func::Sqrt, x), g.call(Func::Exp, y));
        let q = g.div(sx, ey);
        let (lx, ty) = (g.call(Func::Ln, x), g.call(Func::Tan, y));
        let p = g.mul(lx, ty);
        let f = g.add(q, p);
        let (xv, yv) = (2.0f64, 0.4f64);
        let dx = 0.5 / xv.sqrt() / yv.exp() + yv.tan() / xv;
        let dy = -xv.sqrt() / yv.exp() + xv.ln() / yv.cos().powi(2);
        let (dfdx, dfdy) = (g.derivative(f, X), g.derivative(f, Y));
        assert!((g.eval(dfdx, &at(xv, yv)) - dx).abs() < 1e-14);
        assert!((g.eval(dfdy, &at(xv, yv)) - dy).abs() < 1e-13);
    }

    #[test]
    fn draws_are_never_shared_and_have_no_derivative() {
        let mut g = Graph::default();
        let x = g.leaf(X);
        let d = g.leaf(Leaf::Sample(0));
        let (n1, n2, u1) = (
            g.draw(Draw::Normal, None),
            g.draw(Draw::Normal, None),
            g.draw(Draw::Uniform, None),
        );
        assert_ne!(n1, n2, "two call sites are two draws");
        assert_eq!(g.sites, [Draw::Normal, Draw::Normal, Draw::Uniform]);
        assert_eq!(g.nodes[n2], Node::Draw(Draw::Normal, 1));
        // f = d * n1 + x * u1: df/dd = n1, df/dx = u1, and nothing wrt a draw's "value"
        let a = g.mul(d, n1);
        let b = g.mul(x, u1);
        let f = g.add(a, b);
        assert_eq!(g.derivative(f, Leaf::Sample(0)), n1);
        assert_eq!(g.derivative(f, X), u1);
        let dn = g.derivative(n1, X);
        assert_eq!(g.value_of(dn), Some(0.0));
        assert_eq!(g.draw_in(&[f]), Some(Draw::Normal));
        assert_eq!(g.draw_in(&[b]), Some(Draw::Uniform));
        assert_eq!(g.draw_in(&[x, d]), None);
        // in evaluation (and the sample Jacobian) a draw is its mean
        assert_eq!(g.eval(f, &|_| 2.0), 2.0 * 0.0 + 2.0 * 0.5);
    }

    #[test]
    fn evaluate_agrees_with_eval_and_shares_nodes() {
        // f = sin(x) * y^3 + atan2(y, x), g = if x < y { f } else { -f }
        let mut g = Graph::default();
        let (x, y) = (g.leaf(X), g.leaf(Y));
        let sx = g.call(Func::Sin, x);
        let y3 = g.powi(y, 3);
        let p = g.mul(sx, y3);
        let a = g.call2(Func2::Atan2, y, x);
        let f = g.add(p, a);
        let c = g.cmp(Cmp::Lt, x, y);
        let nf = g.neg(f);
        let s = g.select(c, f, nf);
        for (xv, yv) in [(0.7, -1.3), (-0.2, 0.4)] {
            let values = g.evaluate(&[f, s, x], &at(xv, yv));
            assert_eq!(values, [g.eval(f, &at(xv, yv)), g.eval(s, &at(xv, yv)), xv]);
        }
    }

    #[test]
    fn sample_states_are_differentiated_like_states() {
        // g = exp(-d) + d * x: dg/dd = -exp(-d) + x, dg/dx = d
        let mut g = Graph::default();
        let (x, d) = (g.leaf(X), g.leaf(Leaf::Sample(1)));
        let nd = g.neg(d);
        let e = g.call(Func::Exp, nd);
        let p = g.mul(d, x);
        let f = g.add(e, p);
        let (dv, xv) = (0.3f64, -1.2f64);
        let at = |l: Leaf| if l == X { xv } else { dv };
        let dd = g.derivative(f, Leaf::Sample(1));
        let dx = g.derivative(f, X);
        assert!((g.eval(dd, &at) - (-(-dv).exp() + xv)).abs() < 1e-15);
        assert_eq!(g.eval(dx, &at), dv);
        let other = g.derivative(f, Leaf::Sample(0));
        assert_eq!(g.value_of(other), Some(0.0));
    }
}
