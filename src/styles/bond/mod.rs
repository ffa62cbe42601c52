//! Bond styles. OWNER: engine helper.

pub fn names() -> Vec<&'static str> {
    vec![]
}
