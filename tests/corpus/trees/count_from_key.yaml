# expect: value of `n` is not a Count
# expect: `-5` is not a count
# A negative count through a key is refused where the key is given.
trees:
  main:
    blackboard: { n: -5 }
    root:
      RetryUntilSuccessful: { num_attempts: "{n}", child: AlwaysFailure }
