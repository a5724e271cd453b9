fn main() {
    println!("{}", deoc::mujoco::version_string());
}
