//! The counter sees an allocation (so a no-allocation test can fail).

#[global_allocator]
static GLOBAL: alloc_count::Counting = alloc_count::Counting;

#[test]
fn an_allocation_is_counted_and_none_outside_the_closure() {
    let (v, n) = alloc_count::allocations(|| vec![1u8; 64]);
    assert_eq!((v.len(), n), (64, 1));
    let (_, n) = alloc_count::allocations(|| 2 + 2);
    assert_eq!(n, 0);
}
