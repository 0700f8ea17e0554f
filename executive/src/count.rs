//! The number of runs of a loop (`Repeat`'s `num_cycles`, `RetryUntilSuccessful`'s
//! `num_attempts`): a count, or -1 for no limit.
//!
//! As a port type it makes any other negative number impossible wherever the value comes from:
//! a literal, a `blackboard:` value, `--set n=-5`, or a `SetBlackboard` into the key are all
//! converted to the key's type when the tree is checked, so `-5` is a located load error instead
//! of a loop that never ends. A node that writes the key writes a `Count`, which cannot be
//! invalid.

use serde::{Deserialize, Serialize};

/// How many times: `n` (0 or more), or without limit (written -1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "i64", into = "i64")]
pub enum Count {
    /// At most this many.
    Limited(u64),
    /// No limit (-1).
    Unlimited,
}

impl Count {
    /// Has a loop that ran `runs` times reached the count?
    pub fn reached(self, runs: u64) -> bool {
        match self {
            Count::Limited(n) => runs >= n,
            Count::Unlimited => false,
        }
    }
}

/// A number that is not a count.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not a count: use 0 or more, or -1 for no limit")]
pub struct NotACount(pub i64);

impl TryFrom<i64> for Count {
    type Error = NotACount;

    fn try_from(n: i64) -> Result<Count, NotACount> {
        match n {
            -1 => Ok(Count::Unlimited),
            n => u64::try_from(n)
                .map(Count::Limited)
                .map_err(|_| NotACount(n)),
        }
    }
}

impl From<Count> for i64 {
    fn from(c: Count) -> i64 {
        match c {
            Count::Limited(n) => i64::try_from(n).unwrap_or(i64::MAX),
            Count::Unlimited => -1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minus_one_is_unlimited_and_other_negatives_are_refused() {
        assert_eq!(Count::try_from(-1), Ok(Count::Unlimited));
        assert_eq!(Count::try_from(3), Ok(Count::Limited(3)));
        assert_eq!(Count::try_from(-5), Err(NotACount(-5)));
        let e = rosie_yaml::from_value::<Count>(&rosie_yaml::YamlValue::plain("-5")).unwrap_err();
        assert!(e.message.contains("`-5` is not a count"), "{e}");
        assert!(Count::Limited(2).reached(2) && !Count::Unlimited.reached(u64::MAX));
        assert_eq!(i64::from(Count::Unlimited), -1);
    }
}
