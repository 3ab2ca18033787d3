/* Test-only stand-in for Windows' bcryptprimitives.dll, which wine 8 lacks.
 *
 * Rust's standard library on Windows imports ProcessPrng from bcryptprimitives.dll
 * (present on Windows 10 and 11) for the random keys of its hash maps; without the DLL
 * the loader refuses the FMU's DLL under wine. This shim exports ProcessPrng and fills
 * the buffer from RtlGenRandom (advapi32's SystemFunction036, which wine has). It is
 * built by scripts/test.d/70-windows.sh next to the test driver only; it is never put
 * into an FMU (a real Windows has the genuine DLL). */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len) {
    while (len > 0) {
        ULONG chunk = len > 0x40000000 ? 0x40000000 : (ULONG)len;
        if (!SystemFunction036(data, chunk)) return FALSE;
        data += chunk;
        len -= chunk;
    }
    return TRUE;
}
