/* Test-only stand-in for Windows' bcryptprimitives.dll, which wine 8 lacks.
 * Rust's standard library (1.78 and newer) imports ProcessPrng from it; real
 * Windows 10 and newer have it. Built by `cargo xtask test` with MinGW-w64 and
 * placed next to the Windows build of the cosim master, never inside an FMU. */
#include <windows.h>
#include <ntsecapi.h>

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T length)
{
    return RtlGenRandom(data, (ULONG)length);
}
