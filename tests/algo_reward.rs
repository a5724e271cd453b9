//! Reward entering learning (spec §3, §5) by hand.

use deoc::algo::reward::augmented_reward;

#[test]
fn augmented_reward_hand_computation() {
    // DEOC on hopper: r = 3, scale 0.1, τ = 0.2, bonus 0.5, no switch:
    //   (1 − 0.2)·0.3 + 0.2·0.5 = 0.24 + 0.1 = 0.34.
    assert!((augmented_reward(3.0, 0.1, 0.0, false, 0.5, 0.2) - 0.34).abs() < 1e-15);
    // With dc = 0.05 charged at a switch: 0.8·(0.3 − 0.05) + 0.1 = 0.3.
    assert!((augmented_reward(3.0, 0.1, 0.05, true, 0.5, 0.2) - 0.3).abs() < 1e-15);
    // dc is not charged without a switch.
    assert!((augmented_reward(3.0, 0.1, 0.05, false, 0.5, 0.2) - 0.34).abs() < 1e-15);
    // PPO / OC (τ = 0): the scaled reward, the bonus has no effect.
    assert_eq!(augmented_reward(3.0, 1.0, 0.0, false, 123.0, 0.0), 3.0);
}
